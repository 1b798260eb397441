// The render options of the marching features: --preintegrated (dvr only),
// --constant-thickness (thin view only) and --no-ess, as a user runs them;
// --no-ess writes the same picture as the default; with the views' options:
// a --stereo --preintegrated pair equals the CPU pair, --context
// --wireframe --no-ess the picture with skipping.
#include <gtest/gtest.h>

#include "CliTestUtil.hpp"
#include "scene/Image.hpp"

namespace thinvol::test {
namespace {

class MarchOptionsCli : public CliFixture {};

TEST_F(MarchOptionsCli, MisappliedOptionsAreOneErrorLine) {
  expectOneErrorLine(run({"render", "--demo", "dome", "--mode", "iso", "--preintegrated", "--out",
                          (dir / "a.png").string()}),
                     "--preintegrated", "dvr");
  expectOneErrorLine(run({"render", "--demo", "dome", "--context", "--constant-thickness", "--out",
                          (dir / "b.png").string()}),
                     "--constant-thickness", "thin view");
}

TEST_F(MarchOptionsCli, NoEssWritesTheSamePicture) {
  const std::vector<std::string> common = {
      "render", "--demo", "dome", "--fit",           "--size",
      "64",     "--mode", "dvr",  "--preintegrated", "--constant-thickness", "--require-gpu"};
  auto withOut = [&](std::vector<std::string> args, const std::string& name) {
    args.push_back("--out");
    args.push_back((dir / name).string());
    return args;
  };
  RunResult a = run(withOut(common, "ess.png"));
  ASSERT_EQ(a.code, 0) << a.err;
  std::vector<std::string> off = common;
  off.push_back("--no-ess");
  RunResult b = run(withOut(off, "no-ess.png"));
  ASSERT_EQ(b.code, 0) << b.err;
  const std::string pa = slurp(dir / "ess.png"), pb = slurp(dir / "no-ess.png");
  EXPECT_GT(pa.size(), 100u);
  EXPECT_EQ(pa, pb) << "--no-ess changed the picture";
}

TEST_F(MarchOptionsCli, StereoPreintegratedPairEqualsTheCpuPair) {
  const std::vector<std::string> common = {"render", "--demo",   "dome",
                                           "--size", "64x48",    "--mode",
                                           "dvr",    "--stereo", "--preintegrated"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = common;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  RunResult r = run(with({"--require-gpu", "-o", (dir / "gpu.png").string()}));
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(with({"--cpu", "-o", (dir / "cpu.png").string()}));
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"render", "--require-gpu", "--demo", "dome", "--size", "64x48", "--mode", "dvr",
           "--stereo", "-o", (dir / "post.png").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* eye : {"left", "right"}) {
    auto g = readPngRGBA(dir / ("gpu_" + std::string(eye) + ".png"));
    auto c = readPngRGBA(dir / ("cpu_" + std::string(eye) + ".png"));
    auto post = readPngRGBA(dir / ("post_" + std::string(eye) + ".png"));
    ASSERT_TRUE(g.ok() && c.ok() && post.ok()) << eye;
    EXPECT_LE(compareImages(*g, *c).rmse, 2.0) << eye << ": GPU vs CPU";
    EXPECT_GT(compareImages(*g, *post).rmse, 0.05) << eye << ": --preintegrated has no effect";
  }
}

TEST_F(MarchOptionsCli, WireframeWithoutSkippingWritesTheSamePicture) {
  const std::vector<std::string> common = {"render", "--demo", "dome",       "--context",
                                           "--size", "64x48",  "--wireframe"};
  std::vector<std::string> a = common, b = common;
  a.insert(a.end(), {"-o", (dir / "ess.png").string()});
  b.insert(b.end(), {"--no-ess", "-o", (dir / "no-ess.png").string()});
  RunResult ra = run(a);
  ASSERT_EQ(ra.code, 0) << ra.err;
  RunResult rb = run(b);
  ASSERT_EQ(rb.code, 0) << rb.err;
  auto pa = readPngRGBA(dir / "ess.png"), pb = readPngRGBA(dir / "no-ess.png");
  ASSERT_TRUE(pa.ok() && pb.ok());
  EXPECT_EQ(compareImages(*pa, *pb).maxAbs, 0.0) << "--no-ess changed the picture";
  // The wire is there: the picture differs from the plain surface's.
  RunResult rp = run({"render", "--demo", "dome", "--context", "--size", "64x48", "--no-ess", "-o",
                      (dir / "plain.png").string()});
  ASSERT_EQ(rp.code, 0) << rp.err;
  EXPECT_GT(compareImages(*pb, readPngRGBA(dir / "plain.png").value()).rmse, 1.0)
      << "--wireframe --no-ess drew no edges";
}

}  // namespace
}  // namespace thinvol::test
