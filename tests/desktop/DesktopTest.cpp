// `thinvol desktop` under a real X server (Xvfb) with the real lavapipe
// device and the validation layer on: the window's screenshot equals the
// headless render of the same camera, idle frames do not re-render, and no
// display is one clear line. Any Vulkan validation message fails.
#include "DesktopFixture.hpp"
#include "scene/Image.hpp"

namespace thinvol::test {
namespace {

TEST_F(DesktopTest, ScreenshotEqualsTheHeadlessRenderOfTheSameCamera) {
  for (const std::string cam : {"persp", "ortho"}) {
    std::vector<std::string> view = {"--demo", "scroll", "--size", "200x120", "--camera", cam};
    auto args = view;
    for (const char* a : {"--frames", "3", "--screenshot"}) args.push_back(a);
    args.push_back((dir / ("window-" + cam + ".png")).string());
    args.insert(args.begin(), "desktop");
    RunResult w = run(args);
    ASSERT_EQ(w.code, 0) << w.err;
    expectNoValidation(w.err);
    auto ref = view;
    ref.insert(ref.begin(), "render");
    for (const char* a : {"--opaque", "-o"}) ref.push_back(a);
    ref.push_back((dir / ("render-" + cam + ".png")).string());
    RunResult r = run(ref);
    ASSERT_EQ(r.code, 0) << r.err;
    auto a = readPngRGBA(dir / ("window-" + cam + ".png"));
    auto b = readPngRGBA(dir / ("render-" + cam + ".png"));
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(a->width, 200);
    ASSERT_EQ(a->height, 120);
    ASSERT_EQ(b->width, 200);
    ImageDiff d = compareImages(*a, *b);
    EXPECT_LE(d.rmse, 1.0) << cam;  // <= 1/255
    // Not a black frame on both sides: the scroll is in view.
    double sum = 0;
    for (const auto& p : a->pixels) sum += p.r + p.g + p.b;
    EXPECT_GT(sum / a->pixels.size(), 0.01) << cam;
  }
}

TEST_F(DesktopTest, IdleFramesReuseTheLastRender) {
  fs::path dump = dir / "state.json";
  RunResult r = run({"desktop", "--demo", "scroll", "--size", "160x100", "--frames", "100",
                     "--dump-state", dump.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  expectNoValidation(r.err);
  auto j = readJson(dump);
  EXPECT_EQ(j["frames"], 100);
  EXPECT_EQ(j["renders"], 1);  // 99 unchanged frames, 0 renders
  EXPECT_EQ(j["validation_errors"], 0);
  EXPECT_EQ(j["validation_warnings"], 0);
}

TEST_F(DesktopTest, NoDisplayIsOneClearLine) {
  std::string saved = std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "";
  unsetenv("DISPLAY");
  unsetenv("WAYLAND_DISPLAY");
  RunResult r = run({"desktop", "--demo", "scroll", "--frames", "1"});
  setenv("DISPLAY", saved.c_str(), 1);
  expectOneErrorLine(r, "desktop", "no display");
}

// A session written by `apply` is continued: the window opens it, changes
// nothing without input, and saves it again on exit, loadable and equal.
TEST_F(DesktopTest, ContinuesASessionAndSavesItOnExit) {
  fs::path strokes = write("strokes.json",
                           R"([{"tool": "front", "sign": 1, "strength": 4.0, "angle_deg": 3,
                                "origin": [200, 60, 300], "direction": [0, 0, -1],
                                "duration_s": 1}])");
  fs::path session = dir / "session";
  RunResult a =
      run({"apply", "--demo", "scroll", "--strokes", strokes.string(), "--out", session.string()});
  ASSERT_EQ(a.code, 0) << a.err;
  std::string before = slurp(session / "ray_lengths.csv");
  fs::path dump = dir / "state.json";
  RunResult d = run({"desktop", "--session", session.string(), "--size", "160x100", "--frames", "3",
                     "--dump-state", dump.string()});
  ASSERT_EQ(d.code, 0) << d.err;
  expectNoValidation(d.err);
  EXPECT_NE(d.err.find("session saved to"), std::string::npos) << d.err;
  EXPECT_EQ(readJson(dump)["saves"], 1);
  EXPECT_EQ(slurp(session / "ray_lengths.csv"), before);
  auto settings = readJson(session / "session.json");
  EXPECT_EQ(settings["tool"]["tool"], "front");  // the session's tool, continued
  // Data options and a session at once are refused, in one line.
  expectOneErrorLine(run({"desktop", "--session", session.string(), "--demo", "scroll"}),
                     "--session", "drop the data options");
}

// `thinvol` without a subcommand: no XR runtime here, a display exists, so
// it opens the desktop window on the demo (and says so); SIGTERM ends it
// cleanly (exit 0, the same path as closing the window).
TEST_F(DesktopTest, MainJobOpensTheWindowWhenADisplayExists) {
  if (!onPath("xdotool")) GTEST_SKIP() << "xdotool is not installed";
  Child app = spawn({THINVOL_BINARY}, dir / "stdout.txt", dir / "stderr.txt", dir);
  EXPECT_TRUE(xdo("search --sync --name '^thinvol$'")) << slurp(dir / "stderr.txt");
  kill(app.pid, SIGTERM);
  EXPECT_EQ(app.wait(std::chrono::seconds(60)), 0) << slurp(dir / "stderr.txt");
  std::string err = slurp(dir / "stderr.txt");
  EXPECT_NE(err.find("opening the desktop window"), std::string::npos) << err;
  expectNoValidation(err);
  EXPECT_FALSE(fs::exists(dir / "thinvol-demo.png"));
}

// Neither XR nor a display: the headless render of the demo, said on stderr.
TEST_F(DesktopTest, MainJobRendersHeadlessWithoutADisplay) {
  std::string saved = std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "";
  unsetenv("DISPLAY");
  unsetenv("WAYLAND_DISPLAY");
  Child app = spawn({THINVOL_BINARY}, dir / "stdout.txt", dir / "stderr.txt", dir);
  int code = app.wait(std::chrono::seconds(120));
  setenv("DISPLAY", saved.c_str(), 1);
  std::string err = slurp(dir / "stderr.txt");
  EXPECT_EQ(code, 0) << err;
  EXPECT_NE(err.find("no XR runtime and no display"), std::string::npos) << err;
  auto png = readPngRGBA(dir / "thinvol-demo.png");
  ASSERT_TRUE(png.ok()) << err;
  EXPECT_EQ(png->width, 900);
}

class DesktopDocs : public CliFixture {};

// docs/cli.md stays true to `thinvol desktop --help` (as tests/cli does for
// the other subcommands); needs no display.
TEST_F(DesktopDocs, CliPageListsEveryDesktopOption) {
  std::string doc = slurp(fs::path(THINVOL_SOURCE_DIR) / "docs" / "cli.md");
  ASSERT_NE(doc.find("## `thinvol desktop`"), std::string::npos);
  RunResult h = run({"desktop", "--help"});
  ASSERT_EQ(h.code, 0);
  std::size_t pos = 0, options = 0;
  while ((pos = h.out.find("--", pos)) != std::string::npos) {
    std::size_t end = h.out.find_first_of(" ,=\n", pos);
    std::string opt = h.out.substr(pos, end - pos);
    pos = end;
    if (opt == "--help") continue;
    ++options;
    EXPECT_NE(doc.find("`" + opt), std::string::npos) << opt << " missing in docs/cli.md";
  }
  EXPECT_GT(options, 30u);
  // --help says whether the screenshot includes the panel.
  EXPECT_NE(h.out.find("without the panel"), std::string::npos) << h.out;
}

}  // namespace
}  // namespace thinvol::test
