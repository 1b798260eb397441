// Chunked volumes on the command line: `check` describes an OME-Zarr store
// and the shell's brick set from metadata alone (it reads no chunk), and
// `render` of a store equals the render of the volume it was made from.
#include <gtest/gtest.h>

#include "CliTestUtil.hpp"

#include <filesystem>
#include <string>

namespace fs = std::filesystem;

namespace {

class ChunkedSourceCli : public thinvol::test::CliFixture {
 protected:
  // The demo scroll and a 3-level OME-Zarr of its volume.
  void makeStore() {
    ASSERT_EQ(run({"demo", "scroll", "--out", (dir / "scroll").string()}).code, 0);
    auto r = run({"convert", (dir / "scroll/volume.nrrd").string(), "--out", store().string(),
                  "--chunk", "32", "--levels", "3"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  fs::path store() const { return dir / "scroll.zarr"; }
  std::vector<std::string> meshes() const {
    return {"--curved", (dir / "scroll/curved.obj").string(), "--flat",
            (dir / "scroll/flat.obj").string()};
  }
};

TEST_F(ChunkedSourceCli, CheckDescribesTheStoreAndTheShellWithoutReadingChunks) {
  ASSERT_NO_FATAL_FAILURE(makeStore());
  // No chunk of any level is left: check must not need one.
  std::size_t removed = 0;
  for (const auto& e : fs::recursive_directory_iterator(store()))
    if (e.is_regular_file() && e.path().filename().string().front() != '.') ++removed;
  for (int l = 0; l < 3; ++l)
    for (const auto& e : fs::directory_iterator(store() / std::to_string(l)))
      if (e.is_directory()) fs::remove_all(e.path());
  ASSERT_GT(removed, 10u);
  std::vector<std::string> args = {"check", "--volume", store().string()};
  for (auto& m : meshes()) args.push_back(m);
  auto r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("format       ome-zarr v2 (ngff 0.4) (read lazily)"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("level 2      32 x 32 x 22"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("shell bricks (32^3"), std::string::npos) << r.out;
  // Level 0 of the 128 x 128 x 88 scroll has 4 x 4 x 3 = 48 bricks of 32^3.
  EXPECT_NE(r.out.find(" of 48 bricks"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("inside       100.0%"), std::string::npos) << r.out;
}

TEST_F(ChunkedSourceCli, RenderOfTheStoreEqualsRenderOfTheVolume) {
  ASSERT_NO_FATAL_FAILURE(makeStore());
  auto render = [&](const std::string& volume, const std::string& out,
                    std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"render", "--cpu", "--volume", volume};
    for (auto& m : meshes()) args.push_back(m);
    for (auto& e : {"--fit", "--size", "96"}) args.push_back(e);
    for (auto& e : extra) args.push_back(e);
    args.push_back("-o");
    args.push_back((dir / out).string());
    return run(args);
  };
  auto a = render((dir / "scroll/volume.nrrd").string(), "nrrd.png");
  auto b = render(store().string(), "zarr.png");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(thinvol::test::slurp(dir / "nrrd.png"), thinvol::test::slurp(dir / "zarr.png"));
  // A coarser level renders too, and differs.
  auto c = render(store().string(), "coarse.png", {"--level", "1"});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(thinvol::test::slurp(dir / "nrrd.png"), thinvol::test::slurp(dir / "coarse.png"));
  // A level the store does not have: one line.
  auto d = render(store().string(), "none.png", {"--level", "3"});
  thinvol::test::expectOneErrorLine(d, store().string(), "level 3 does not exist");
  EXPECT_FALSE(fs::exists(dir / "none.png"));
}

}  // namespace

// --streaming on: the view's bricks through the GPU brick pool (or, with
// --cpu, the box around them read into memory) give the image of the store
// read whole, byte for byte; the plan is printed before anything is read.
TEST_F(ChunkedSourceCli, StreamedRenderEqualsTheStoreReadWhole) {
  ASSERT_NO_FATAL_FAILURE(makeStore());
  auto render = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {"render", "--volume", store().string()};
    for (auto& m : meshes()) args.push_back(m);
    for (auto& e : {"--fit", "--size", "96", "--tf-min", "20", "--tf-max", "200"})
      args.push_back(e);
    for (auto& e : extra) args.push_back(e);
    args.push_back("-o");
    args.push_back((dir / out).string());
    return run(args);
  };
  for (const char* backend : {"--require-gpu", "--cpu"}) {
    std::vector<std::string> b = {backend};
    auto whole = b, streamed = b;
    whole.insert(whole.end(), {"--streaming", "off"});
    streamed.insert(streamed.end(), {"--streaming", "on"});
    auto a = render("whole.png", whole);
    auto s = render("streamed.png", streamed);
    ASSERT_EQ(a.code, 0) << a.err;
    ASSERT_EQ(s.code, 0) << s.err;
    EXPECT_EQ(thinvol::test::slurp(dir / "whole.png"), thinvol::test::slurp(dir / "streamed.png"))
        << backend << "\n" << s.err;
    if (b.front() == "--require-gpu") {
      const auto plan = s.err.find("streaming " + store().string() + ": level 0, ");
      const auto done = s.err.find("bricks resident");
      EXPECT_NE(plan, std::string::npos) << s.err;
      EXPECT_NE(done, std::string::npos) << s.err;
      EXPECT_LT(plan, done) << s.err;
      EXPECT_NE(s.err.find("first the coarsest level 2"), std::string::npos) << s.err;
    }
  }
  // --max-wait 0 writes what is resident at once (here nothing yet) and says so.
  auto w = render("waited.png", {"--require-gpu", "--streaming", "on", "--max-wait", "0"});
  ASSERT_EQ(w.code, 0) << w.err;
  EXPECT_TRUE(fs::exists(dir / "waited.png"));
  EXPECT_NE(w.err.find("--max-wait passed"), std::string::npos) << w.err;
  // --require-gpu: no silent CPU fallback.
  auto strict = render("strict.png", {"--require-gpu", "--streaming", "on", "--gpu-memory", "1K"});
  EXPECT_EQ(strict.code, 2) << strict.err;
  EXPECT_NE(strict.err.find("(--require-gpu)"), std::string::npos) << strict.err;
  EXPECT_FALSE(fs::exists(dir / "strict.png"));
  // A pool too small for any level's bricks: the CPU reference, with a warning.
  auto tiny = render("tiny.png", {"--streaming", "on", "--gpu-memory", "1K"});
  ASSERT_EQ(tiny.code, 0) << tiny.err;
  EXPECT_NE(tiny.err.find("using the CPU reference renderer"), std::string::npos) << tiny.err;
  auto bad = render("bad.png", {"--streaming", "on", "--cache-memory", "lots"});
  thinvol::test::expectOneErrorLine(bad, "--cache-memory", "not a size");
  EXPECT_FALSE(fs::exists(dir / "bad.png"));
  auto noDir = render("nd.png", {"--cache-dir-size", "1G"});
  thinvol::test::expectOneErrorLine(noDir, "--cache-dir-size", "needs --cache-dir");
  auto badSize = render("bs.png", {"--cache-dir", (dir / "cache").string(), "--cache-dir-size", "x"});
  thinvol::test::expectOneErrorLine(badSize, "--cache-dir-size", "not a size");
  auto cpuWait = render("cw.png", {"--cpu", "--max-wait", "1"});
  thinvol::test::expectOneErrorLine(cpuWait, "--max-wait", "applies to the GPU");
}
