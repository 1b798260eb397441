// `thinvol desktop` on a streamed OME-Zarr store (--streaming on): the view
// comes through the GPU brick pool, refined as bricks arrive and re-rendered
// only then; once the dump says every brick is resident, the screenshot
// equals the window on the store read whole, and the thin and classical
// views both draw.
#include "DesktopFixture.hpp"
#include "scene/Image.hpp"

namespace thinvol::test {
namespace {

class DesktopStreamingTest : public DesktopTest {
 protected:
  void makeStore() {
    ASSERT_EQ(run({"demo", "scroll", "--out", (dir / "scroll").string()}).code, 0);
    auto r = run({"convert", (dir / "scroll/volume.nrrd").string(), "--out",
                  (dir / "s.zarr").string(), "--chunk", "32", "--levels", "3"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  RunResult window(const std::string& tag, const std::string& streaming,
                   std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"desktop",      "--volume",
                                     (dir / "s.zarr").string(),
                                     "--curved",     (dir / "scroll/curved.obj").string(),
                                     "--flat",       (dir / "scroll/flat.obj").string(),
                                     "--size",       "160x100",
                                     "--tf-min",     "20",
                                     "--tf-max",     "200",
                                     "--no-panel",   "--frames",
                                     "40",           "--streaming",
                                     streaming,      "--screenshot",
                                     (dir / (tag + ".png")).string(),
                                     "--dump-state", (dir / (tag + ".json")).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return run(args);
  }
};

TEST_F(DesktopStreamingTest, StreamedWindowConvergesToTheWholeVolumesImage) {
  ASSERT_NO_FATAL_FAILURE(makeStore());
  for (std::vector<std::string> view :
       {std::vector<std::string>{"--fit"}, std::vector<std::string>{"--context"}}) {
    RunResult s = window("streamed", "on", view);
    ASSERT_EQ(s.code, 0) << s.err;
    expectNoValidation(s.err);
    EXPECT_NE(s.err.find("streaming "), std::string::npos) << s.err;
    RunResult w = window("whole", "off", view);
    ASSERT_EQ(w.code, 0) << w.err;
    auto j = readJson(dir / "streamed.json");
    ASSERT_TRUE(j["streaming"].is_object()) << j.dump();
    EXPECT_TRUE(j["streaming"]["complete"].get<bool>()) << j.dump();
    EXPECT_GT(j["streaming"]["bytes_read"].get<std::uint64_t>(), 0u);
    // Rendered when bricks came in, not every frame.
    EXPECT_GE(j["renders"].get<int>(), 1);
    EXPECT_LT(j["renders"].get<int>(), 40);
    EXPECT_TRUE(readJson(dir / "whole.json")["streaming"].is_null());
    auto a = readPngRGBA(dir / "streamed.png"), b = readPngRGBA(dir / "whole.png");
    ASSERT_TRUE(a.ok() && b.ok());
    if (view.front() == "--fit") {
      EXPECT_EQ(compareImages(*a, *b).maxAbs, 0.0) << view.front();
    } else {
      // The classical view: bricks off the shell are drawn from the
      // coarsest level (only the shell's are streamed at full resolution).
      EXPECT_LE(compareImages(*a, *b).rmse, 10.0) << view.front();
    }
    double sum = 0;
    for (const auto& p : a->pixels) sum += p.r + p.g + p.b;
    EXPECT_GT(sum / double(a->pixels.size()), 0.01) << view.front();
  }
}

}  // namespace
}  // namespace thinvol::test
