// The render options of the marching features: --preintegrated (dvr only),
// --constant-thickness (thin view only) and --no-ess, as a user runs them;
// --no-ess writes the same picture as the default.
#include <gtest/gtest.h>

#include "CliTestUtil.hpp"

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
      "64",     "--mode", "dvr",  "--preintegrated", "--constant-thickness"};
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

}  // namespace
}  // namespace thinvol::test
