// thinvol render --stereo / --ipd and --wireframe, run as a user runs them:
// both eye files written, the GPU pair equal to the CPU pair, the eyes apart
// by the IPD (the left eye sees the scene shifted right), bad combinations
// are one error line and exit 2 with nothing written.
#include <gtest/gtest.h>

#include "CliTestUtil.hpp"
#include "scene/Image.hpp"

namespace thinvol::test {
namespace {

using StereoCli = CliFixture;

TEST_F(StereoCli, StereoWritesBothEyesEqualToTheCpuPair) {
  const std::vector<std::string> common = {"render", "--demo",   "dome",  "--size",
                                           "64x48",  "--stereo", "--ipd", "12"};
  const std::vector<std::string> gpu = {"--require-gpu"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = common;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  RunResult r = run(with({gpu[0], "-o", (dir / "gpu.png").string()}));
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(with({"--cpu", "-o", (dir / "cpu").string()}));
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(with({gpu[0], "--no-multiview", "-o", (dir / "twopass.png").string()}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "gpu.png"));
  for (const char* eye : {"left", "right"}) {
    auto g = readPngRGBA(dir / ("gpu_" + std::string(eye) + ".png"));
    auto c = readPngRGBA(dir / ("cpu_" + std::string(eye) + ".png"));
    ASSERT_TRUE(g.ok() && c.ok()) << eye;
    EXPECT_LE(compareImages(*g, *c).rmse, 2.0) << eye;
    auto t = readPngRGBA(dir / ("twopass_" + std::string(eye) + ".png"));
    ASSERT_TRUE(t.ok()) << eye;
    EXPECT_LE(compareImages(*g, *t).rmse, 1.0) << eye << ": multiview vs a pass per eye";
  }
  auto l = readPngRGBA(dir / "gpu_left.png").value();
  auto rr = readPngRGBA(dir / "gpu_right.png").value();
  EXPECT_GT(compareImages(l, rr).rmse, 1.0) << "the eyes differ";
  // Parallel axes: the left eye (offset -ipd/2 along right) sees the sheet
  // further right than the right eye does.
  auto centroidX = [](const ImageRGBA& img) {
    double sx = 0.0, sa = 0.0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        sx += x * double(img.at(x, y).a);
        sa += img.at(x, y).a;
      }
    return sx / sa;
  };
  EXPECT_GT(centroidX(l), centroidX(rr) + 1.0);
}

TEST_F(StereoCli, BadCombinationsAreOneErrorLine) {
  const std::string out = (dir / "x.png").string();
  expectOneErrorLine(run({"render", "--demo", "dome", "--ipd", "60", "-o", out}), "--ipd",
                     "--stereo");
  expectOneErrorLine(run({"render", "--demo", "dome", "--stereo", "--ipd", "-3", "-o", out}),
                     "--ipd", "");
  expectOneErrorLine(run({"render", "--demo", "dome", "--wireframe", "-o", out}), "--wireframe",
                     "--context");
  expectOneErrorLine(run({"render", "--demo", "dome", "--no-multiview", "-o", out}),
                     "--no-multiview", "--stereo");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(StereoCli, WireframeDrawsEdges) {
  const fs::path plain = dir / "plain.png", wire = dir / "wire.png";
  ASSERT_EQ(
      run({"render", "--demo", "dome", "--context", "--size", "64x48", "-o", plain.string()}).code,
      0);
  RunResult r = run({"render", "--demo", "dome", "--context", "--wireframe", "--size", "64x48",
                     "-o", wire.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(compareImages(readPngRGBA(plain).value(), readPngRGBA(wire).value()).rmse, 1.0);
}

}  // namespace
}  // namespace thinvol::test
