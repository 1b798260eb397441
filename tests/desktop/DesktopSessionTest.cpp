// The window's sessions keep every render option: --wireframe (drawn in the
// classical view: the window's screenshot equals `render --wireframe`), the
// march options and the overlay of a continued session are saved again.
#include <fstream>

#include "DesktopFixture.hpp"
#include "scene/Image.hpp"

namespace thinvol::test {
namespace {

TEST_F(DesktopTest, SessionsKeepEveryRenderOption) {
  const fs::path session = dir / "session", shot = dir / "window.png", ref = dir / "render.png";
  const std::vector<std::string> view = {"--demo",  "scroll",    "--size",
                                         "160x100", "--context", "--wireframe"};
  std::vector<std::string> args = {"desktop", "--session",    session.string(), "--frames",
                                   "3",       "--screenshot", shot.string()};
  args.insert(args.end(), view.begin(), view.end());
  RunResult d = run(args);
  ASSERT_EQ(d.code, 0) << d.err;
  expectNoValidation(d.err);
  std::vector<std::string> r = {"render", "--opaque", "-o", ref.string()};
  r.insert(r.end(), view.begin(), view.end());
  ASSERT_EQ(run(r).code, 0);
  auto a = readPngRGBA(shot), b = readPngRGBA(ref);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LE(compareImages(*a, *b).rmse, 1.0);  // the edges are in the window's view
  auto saved = readJson(session / "session.json");
  EXPECT_EQ(saved["view"]["context"], true);
  EXPECT_EQ(saved["render"]["wireframe"], true);

  // A session holding the march options and an overlay (set in its file:
  // session.json vouches only for the data files) is continued and saved
  // with them.
  saved["render"]["preintegrated"] = true;
  saved["render"]["constant_thickness"] = true;
  saved["render"]["empty_space_skipping"] = false;
  saved["view"]["overlay"] = "distortion";
  saved["view"]["context"] = false;
  std::ofstream(session / "session.json") << saved.dump(2);
  d = run({"desktop", "--session", session.string(), "--size", "160x100", "--frames", "3"});
  ASSERT_EQ(d.code, 0) << d.err;
  expectNoValidation(d.err);
  auto again = readJson(session / "session.json");
  EXPECT_EQ(again["render"]["mode"], saved["render"]["mode"]);
  for (const char* k : {"preintegrated", "constant_thickness", "empty_space_skipping", "wireframe"})
    EXPECT_EQ(again["render"][k], saved["render"][k]) << k;
  EXPECT_EQ(again["view"]["overlay"], "distortion");
  EXPECT_EQ(again["view"]["context"], false);
}

}  // namespace
}  // namespace thinvol::test
