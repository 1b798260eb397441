// Outputs are checked before the work: `render -o` into a missing folder,
// onto a folder or with another extension than .png is one error line at
// once, and nothing is written (before, the render ran first, and x.jpg
// got PNG bytes).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "CliTestUtil.hpp"

namespace fs = std::filesystem;

namespace {

class OutputChecksCli : public thinvol::test::CliFixture {};

TEST_F(OutputChecksCli, BadOutputsFailBeforeRendering) {
  fs::create_directories(dir / "folder");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {(dir / "missing" / "x.png").string(), "does not exist"},
      {(dir / "folder").string(), "name it .png"},
      {(dir / "x.jpg").string(), "name it .png"},
  };
  for (const auto& [out, phrase] : cases) {
    auto r = run({"render", "--demo", "scroll", "--fit", "--size", "64", "-o", out});
    const std::string where = phrase == "does not exist" ? out : "--out";
    thinvol::test::expectOneErrorLine(r, where, phrase);
    EXPECT_FALSE(fs::exists(out) && !fs::is_directory(out)) << out;
  }
  // A folder named like a PNG.
  fs::create_directories(dir / "dir.png");
  thinvol::test::expectOneErrorLine(
      run({"render", "--demo", "scroll", "-o", (dir / "dir.png").string()}),
      (dir / "dir.png").string(), "is a folder");
  // Upper-case extensions are PNG too; --stereo checks both eyes' names.
  auto ok = run({"render", "--demo", "scroll", "--fit", "--size", "48", "-o",
                 (dir / "UP.PNG").string()});
  EXPECT_EQ(ok.code, 0) << ok.err;
  auto stereo = run({"render", "--demo", "scroll", "--stereo", "--size", "32x24", "-o",
                     (dir / "missing" / "pair").string()});
  thinvol::test::expectOneErrorLine(stereo, (dir / "missing" / "pair_left.png").string(),
                                    "does not exist");
}

}  // namespace

namespace {

// export writes beside --out and moves the result in when complete: a bad
// option found after the scene loaded, or SIGINT during the layers, leaves
// no --out folder and no temporary one (before: an empty --out); into an
// existing folder the user's files stay, and an earlier, longer export's
// extra layers go.
class ExportStagingCli : public thinvol::test::CliFixture {
 protected:
  std::vector<std::string> exportArgs(const fs::path& out, std::vector<std::string> extra,
                                      const std::string& layers = "3",
                                      const std::string& size = "32") {
    std::vector<std::string> a = {"export", "--demo", "scroll", "--layers", layers, "--size", size,
                                  "--out",  out.string()};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  // The outputs and their temporary siblings (out.tmp-PID, big.tmp-PID).
  std::size_t entries() {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      n += name.rfind("out", 0) == 0 || name.rfind("big", 0) == 0;
    }
    return n;
  }
};

TEST_F(ExportStagingCli, FailuresLeaveNothingAndExistingFoldersKeepTheirFiles) {
  const std::size_t before = entries();
  const fs::path out = dir / "out";
  auto bad = run(exportArgs(out, {"--tf-min", "200", "--tf-max", "100"}));
  thinvol::test::expectOneErrorLine(bad, "--tf-max", "greater than");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(entries(), before) << "no temporary folder left";

  fs::create_directories(out / "layers");
  std::ofstream(out / "notes.txt") << "mine";
  for (const char* f : {"00.tif", "01.tif", "02.tif", "03.tif", "04.tif"})
    std::ofstream(out / "layers" / f) << "old";
  std::ofstream(out / "layers" / "readme.txt") << "mine too";
  auto ok = run(exportArgs(out, {}));
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  EXPECT_TRUE(fs::exists(out / "layers" / "readme.txt"));
  EXPECT_TRUE(fs::exists(out / "render.png"));
  EXPECT_TRUE(fs::exists(out / "mask.png"));
  for (const char* f : {"00.tif", "01.tif", "02.tif"}) {
    EXPECT_TRUE(fs::exists(out / "layers" / f)) << f;
    EXPECT_GT(fs::file_size(out / "layers" / f), 100u) << f << ": the new layer";
  }
  EXPECT_FALSE(fs::exists(out / "layers" / "03.tif"));
  EXPECT_FALSE(fs::exists(out / "layers" / "04.tif"));
  EXPECT_EQ(entries(), before + 1) << "no temporary folder left";

  // Interrupted: SIGINT into a large export, once its progress shows (the
  // handler is in place by then; a fixed delay raced a slow start under
  // ASan on a loaded machine, where the background job's inherited
  // SIG_IGN still held).
  const fs::path big = dir / "big";
  const std::string err = thinvol::test::shellQuote((dir / "err.txt").string());
  std::string cmd = thinvol::test::shellQuote(THINVOL_BINARY);
  for (const auto& a : exportArgs(big, {"--threads", "1"}, "96", "4096"))
    cmd += " " + thinvol::test::shellQuote(a);
  cmd = "(" + cmd + " 2>" + err + " & pid=$!; for i in $(seq 1200); do grep -q 'export:' " + err +
        " && break; sleep 0.1; done; sleep 1; kill -INT $pid; wait $pid; echo $? >" +
        thinvol::test::shellQuote((dir / "code.txt").string()) + ")";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(thinvol::test::slurp(dir / "code.txt"), "130\n")
      << thinvol::test::slurp(dir / "err.txt");
  EXPECT_NE(thinvol::test::slurp(dir / "err.txt").find("interrupted; nothing was written"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(big));
  fs::remove(dir / "err.txt");
  fs::remove(dir / "code.txt");
  EXPECT_EQ(entries(), before + 1) << "no temporary folder left";
}

}  // namespace
