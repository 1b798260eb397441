// Outputs are checked before the work: `render -o` into a missing folder,
// onto a folder or with another extension than .png is one error line at
// once, and nothing is written (before, the render ran first, and x.jpg
// got PNG bytes).
#include <gtest/gtest.h>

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
