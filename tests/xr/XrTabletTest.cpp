// The tablet on Monado's remote driver: the left controller holds it, the
// right one aims at its widgets, placed from the panel's layout under Dear
// ImGui's default style (ProggyClean 13 px, 7 px per character; window
// padding 8, frame padding 4 x 3, item spacing 8 x 4: a widget row is 19 px
// + 4, a text row 13 + 4, a separator 1 + 4):
//   "context view" checkbox: the 3rd row, y 48..67 → (40, 57)
//   "decrease" radio button: the 15th row, y 300..319, x 95..174 → (140, 309)
//   "select mode" checkbox (XR only): the 21st row, y 414..433 → (40, 423)
//   "expand" button: the 23rd row, y 460..479, x 8..58 → (30, 469)
// (rows: View, mode, context view, perspective, reset camera, TF min, TF
// max, iso, step, front, back, separator, Brush, tool, the radio buttons,
// strength, size, undo/redo/save, separator, "Selection: ...", select mode,
// the expand range, expand/clear). Each click is the trigger held 1 s with
// the ray on the tablet; the app acknowledges with -v lines, and each step
// waits for them (a slow, loaded CPU only makes the test longer).
#include <atomic>
#include <functional>
#include <mutex>

#include "RemoteClient.hpp"
#include "SceneInputs.hpp"
#include "ViewOptions.hpp"
#include "XrTablet.hpp"
#include "XrTabletControl.hpp"
#include "XrTestUtil.hpp"
#include "interaction/Selection.hpp"
#include "interaction/Session.hpp"
#include "scene/Annotation.hpp"
#include "scene/Image.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::test {

namespace {

using Clock = std::chrono::steady_clock;
using app::XrTabletGeometry;

const glm::dvec3 kLocalInRemote(0.0, 1.6, 0.0);  // LOCAL's origin in the remote's space
const glm::dvec3 kLeft(-0.2, 1.3, -0.5);         // the left controller (remote space)

// The right controller 0.25 m in front of the tablet pixel (x, y), aiming
// straight at it (remote space).
RemotePose aimAt(double x, double y) {
  app::EyePose grip;
  grip.position = kLeft - kLocalInRemote;
  const app::EyePose t = XrTabletGeometry::pose(grip);
  const glm::dvec3 local((x / XrTabletGeometry::kPixelsX - 0.5) * XrTabletGeometry::kWidthM,
                         (0.5 - y / XrTabletGeometry::kPixelsY) * XrTabletGeometry::kHeightM, 0.25);
  const glm::dvec3 p = t.position + t.orientation * local + kLocalInRemote;
  RemotePose r;
  r.position = {float(p.x), float(p.y), float(p.z)};
  r.orientation = {float(t.orientation.x), float(t.orientation.y), float(t.orientation.z),
                   float(t.orientation.w)};
  return r;
}

std::vector<std::string> withExtra(std::vector<std::string> args,
                                   const std::vector<std::string>& extra) {
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// One `thinvol -v xr --demo scroll` on the remote driver with a session and
// a capture, the client sending `state` every 10 ms, and the script's steps.
class TabletRun {
 public:
  explicit TabletRun(const fs::path& dir, const std::vector<std::string>& extra = {})
      : session(dir / "session"),
        cap(dir / "capture"),
        outFile_(dir / "out.txt"),
        errFile_(dir / "err.txt"),
        port_(remoteDriverPort(dir / "xdg")) {
    const std::string cmd =
        "exec " + xrEnvironment(Driver::Remote) + " " + port_.env + " " +
        commandLine(withExtra({"-v", "xr", "--demo", "scroll", "--eye-size", "32x24", "--session",
                               session.string(), "--capture", cap.string()},
                              extra)) +
        " </dev/null >" + quote(outFile_.string()) + " 2>" + quote(errFile_.string());
    pid_ = spawnShell(cmd);
    state_.head.center.position = {0.0f, 1.6f, 0.0f};
    state_.left.pose.position = {float(kLeft.x), float(kLeft.y), float(kLeft.z)};
    sender_ = std::thread([this] {
      RemoteClient c;
      while (!stop_ && !c.connect(port_.port))
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      connected = !stop_.load();
      while (!stop_) {
        RemoteData d;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          d = state_;
        }
        if (!c.send(d)) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
  }
  ~TabletRun() {
    if (sender_.joinable()) finish();
  }
  bool spawned() const { return pid_ >= 0; }

  void edit(const std::function<void(RemoteController&)>& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    f(state_.right);
  }
  void trigger(bool down) {
    edit([down](RemoteController& r) {
      r.trigger = down ? 1.0f : 0.0f;
      r.triggerClick = r.triggerTouch = down;
    });
  }
  static void sleepS(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }
  std::string err() const { return slurpFile(errFile_); }

  // The app's stderr holds `needle` (the first failed one is kept).
  bool waitFor(const std::string& needle, double seconds) {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(seconds));
    while (Clock::now() < until) {
      if (err().find(needle) != std::string::npos) return true;
      if (!exited_ && ::waitpid(pid_, &status_, WNOHANG) == pid_) exited_ = true;
      if (exited_) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (failedStep.empty()) failedStep = needle;
    return false;
  }
  // The app's stderr holds `needle` at least `count` times.
  bool waitForCount(const std::string& needle, int count, double seconds) {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(seconds));
    while (Clock::now() < until) {
      const std::string e = err();
      int n = 0;
      for (std::size_t p = e.find(needle); p != std::string::npos; p = e.find(needle, p + 1)) ++n;
      if (n >= count) return true;
      if (!exited_ && ::waitpid(pid_, &status_, WNOHANG) == pid_) exited_ = true;
      if (exited_) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (failedStep.empty()) failedStep = needle + " x" + std::to_string(count);
    return false;
  }
  // The app's resident memory now (bytes; 0 when it is gone).
  std::uint64_t rss() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(in, line);)
      if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
    return 0;
  }
  bool started(double seconds) {
    return waitFor("-> XR_SESSION_STATE_FOCUSED", seconds) &&
           waitFor("xr: first frame rendered", seconds);
  }
  // Aims at the tablet pixel, hovers, clicks; waits for the app's `ack`.
  bool click(double x, double y, const std::string& ack) {
    edit([&](RemoteController& r) { r.pose = aimAt(x, y); });
    sleepS(1.0);  // hover first
    trigger(true);
    sleepS(1.0);
    trigger(false);
    return waitFor(ack, 30);
  }
  // SIGTERM (the session is saved), the sender stopped; the run's result.
  XrRun finish() {
    sleepS(1.0);
    if (!exited_ && pid_ >= 0) {
      ::kill(pid_, SIGTERM);
      const auto until = Clock::now() + std::chrono::seconds(60);
      while (!exited_ && Clock::now() < until) {
        exited_ = ::waitpid(pid_, &status_, WNOHANG) == pid_;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    if (!exited_ && pid_ >= 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status_, 0);
      exited_ = true;
    }
    stop_ = true;
    if (sender_.joinable()) sender_.join();
    XrRun r;
    r.code = WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
    r.out = slurpFile(outFile_);
    r.err = err();
    return r;
  }

  const fs::path session, cap;
  std::atomic<bool> connected{false};
  std::string failedStep;

 private:
  fs::path outFile_, errFile_;
  RemotePort port_;
  pid_t pid_ = -1;
  int status_ = 0;
  bool exited_ = false;
  std::mutex mutex_;
  RemoteData state_;
  std::atomic<bool> stop_{false};
  std::thread sender_;
};

class XrTablet : public XrTestDir {};

// "context view" off, then "decrease". The saved session has tool both −,
// no ray length changed (the trigger did not paint), and the last frame has
// no miniature layer.
TEST_F(XrTablet, AimAndTriggerClickThePanelsWidgets) {
  SKIP_WITHOUT_MONADO();
  TabletRun run(dir);
  ASSERT_TRUE(run.spawned());
  bool ok = run.started(120) && run.click(40, 57, "xr: tablet miniature off");
  ok = ok && run.click(140, 309, "xr: tablet tool both -");
  const XrRun r = run.finish();
  ASSERT_TRUE(run.connected) << r.err;
  ASSERT_TRUE(ok) << "the app never said " << run.failedStep << ":\n" << r.err;
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expectNoValidationMessages(r);
  EXPECT_EQ(r.err.find("xr: painting"), std::string::npos) << r.err;
  // The tablet says where the panel's edges point on M_curv (the demo
  // scroll's M_flat x runs along the sheet) and its scale.
  EXPECT_NE(r.err.find("xr: tablet orientation panel centre: right "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mm on the panel"), std::string::npos) << r.err;

  const json v = readJson(run.cap / "views.json");
  // Projection, floor, the panel's labels, laser and tablet; the miniature
  // (in the eyes) is off.
  EXPECT_EQ(v.at("layers").get<int>(), 5);
  // The labels over the panel: what the demo scroll's shell says at M_flat's
  // centre, on a quad over M_flat's box where the panel is, transparent but
  // for the text and the bar near the edges.
  const json& pl = v.at("panel_labels");
  ASSERT_TRUE(pl.at("shown").get<bool>()) << pl.dump();
  {
    app::SceneInputOptions in;
    in.demo = "scroll";
    in.quiet = true;
    auto scene = app::loadScene(in);
    ASSERT_TRUE(scene.ok());
    auto view = app::resolveView(app::ViewOptions{}, *scene);
    ASSERT_TRUE(view.ok());
    const Shell shell = Shell::build(std::move(scene->mesh), view->front, view->back);
    glm::dvec3 lo, hi;
    shell.flatBounds(lo, hi);
    const ViewAnnotation a = annotateThinView(shell, app::panelLabelCamera(lo, hi));
    ASSERT_TRUE(a.valid);
    EXPECT_EQ(pl.at("right").get<std::string>(), a.right);
    EXPECT_EQ(pl.at("left").get<std::string>(), a.left);
    EXPECT_EQ(pl.at("up").get<std::string>(), a.up);
    EXPECT_EQ(pl.at("down").get<std::string>(), a.down);
    EXPECT_EQ(pl.at("bar_mm").get<double>(), a.barMm);
    const glm::dmat4 T = matrixOf(v.at("panel").at("T_local_flat_column_major"));
    const app::PanelOverlayPlace place = app::panelOverlayPlace(T, lo, hi);
    EXPECT_LT(glm::length(poseOf(pl.at("pose")).position - place.pose.position), 1e-6);
    EXPECT_NEAR(pl.at("size_m").at(0).get<double>(), place.size.x, 1e-9);
    EXPECT_NEAR(pl.at("size_m").at(1).get<double>(), place.size.y, 1e-9);
  }
  auto labels = readPngRGBA(run.cap / "panel_labels.png");
  ASSERT_TRUE(labels.ok()) << labels.error().message();
  EXPECT_EQ(labels->width, pl.at("width").get<int>());
  EXPECT_EQ(labels->height, pl.at("height").get<int>());
  int centre = 0, top = 0, bottom = 0, left = 0, right = 0;
  const int W = labels->width, H = labels->height;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      if (labels->at(x, y).a <= 0.0f) continue;
      const bool midX = x > 0.3 * W && x < 0.7 * W, midY = y > 0.3 * H && y < 0.7 * H;
      centre += midX && midY;
      top += midX && y < 0.3 * H;
      bottom += midX && y > 0.7 * H;
      left += midY && x < 0.3 * W;
      right += midY && x > 0.7 * W;
    }
  EXPECT_EQ(centre, 0);
  EXPECT_GT(top, 20);
  EXPECT_GT(bottom, 20);
  EXPECT_GT(left, 20);
  EXPECT_GT(right, 20);
  EXPECT_FALSE(v.at("miniature").at("visible").get<bool>());
  EXPECT_EQ(v.at("tool").at("tool").get<std::string>(), "both");
  EXPECT_EQ(v.at("tool").at("sign").get<int>(), -1);
  // The ray the app saw hits the tablet where the script aimed.
  const PoseJ aim = poseOf(v.at("hands").at("right_aim"));
  const PoseJ grip = poseOf(v.at("hands").at("left_grip"));
  app::EyePose g;
  g.position = grip.position;
  g.orientation = grip.orientation;
  auto hit = XrTabletGeometry::hit(XrTabletGeometry::pose(g), aim.position,
                                   aim.orientation * glm::dvec3(0, 0, -1));
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->x, 140.0, 1.0);
  EXPECT_NEAR(hit->y, 309.0, 1.0);

  auto data = interaction::loadSession(run.session);
  ASSERT_TRUE(data.ok()) << data.error().message();
  EXPECT_EQ(data->settings.tool.sign, -1);
  for (std::size_t i = 0; i < data->front.size(); ++i) {
    ASSERT_EQ(data->front[i], data->settings.front) << i;
    ASSERT_EQ(data->back[i], data->settings.back) << i;
  }
}

// "select mode" on, a trigger drag on the panel from S to E (the hand
// translated, aiming along -z), then "expand" ([0, 2] mm). The drag's
// rectangle (views.json rect_flat) is where the rays from S and E meet the
// panel; the drag selected exactly the M_flat vertices inside it; expand
// grew that to interaction::expandSelection of it, whose M_curv box is the
// reported one; nothing was painted.
TEST_F(XrTablet, SelectModeDragSelectsTheRectangleOnThePanel) {
  SKIP_WITHOUT_MONADO();
  const glm::dvec3 S(-0.05, 1.58, -0.4), E(0.06, 1.625, -0.4);  // remote space
  auto at = [](const glm::dvec3& p) {
    return [p](RemoteController& r) {
      r.pose = {};
      r.pose.position = {float(p.x), float(p.y), float(p.z)};
    };
  };
  TabletRun run(dir);
  ASSERT_TRUE(run.spawned());
  bool ok = run.started(120) && run.click(40, 423, "xr: tablet select mode on");
  std::size_t dragged = 0;
  if (ok) {
    run.edit(at(S));
    TabletRun::sleepS(1.0);
    run.trigger(true);
    ok = run.waitFor("xr: selecting", 30);
    for (int k = 1; ok && k <= 25; ++k) {
      run.edit(at(S + (E - S) * (k / 25.0)));
      TabletRun::sleepS(0.02);
    }
    TabletRun::sleepS(1.0);
    run.trigger(false);
    ok = ok && run.waitFor(" vertices\n", 30);
    const std::string err = run.err();
    const auto p = err.find("xr: selection ");
    if (p != std::string::npos) dragged = std::stoul(err.substr(p + 14));
  }
  ok = ok && run.click(30, 469, "xr: tablet expand");
  const XrRun r = run.finish();
  ASSERT_TRUE(run.connected) << r.err;
  ASSERT_TRUE(ok) << "the app never said " << run.failedStep << ":\n" << r.err;
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expectNoValidationMessages(r);
  EXPECT_EQ(r.err.find("xr: painting"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("xr: tablet crop box ("), std::string::npos) << r.err;

  const json v = readJson(run.cap / "views.json");
  const json& s = v.at("selection");
  EXPECT_TRUE(s.at("select_mode").get<bool>());
  EXPECT_EQ(v.at("strokes").get<int>(), 0);
  // The rectangle: the rays from S and E (LOCAL = remote − kLocalInRemote)
  // along −z meet the panel's plane.
  const glm::dmat4 T = matrixOf(v.at("panel").at("T_local_flat_column_major"));
  auto hitFlat = [&](const glm::dvec3& remote) {
    const glm::dvec3 o = remote - kLocalInRemote, d(0, 0, -1);
    const glm::dvec3 p0(T[3]), n = glm::normalize(glm::dvec3(T[2]));
    const glm::dvec3 hit = o + glm::dot(n, p0 - o) / glm::dot(n, d) * d;
    return glm::dvec3(glm::inverse(T) * glm::dvec4(hit, 1.0));
  };
  const glm::dvec3 hs = hitFlat(S), he = hitFlat(E);
  const json& rect = s.at("rect_flat");
  ASSERT_TRUE(rect.is_array()) << s.dump();
  EXPECT_NEAR(rect.at(0).get<double>(), hs.x, 0.05);
  EXPECT_NEAR(rect.at(1).get<double>(), hs.y, 0.05);
  EXPECT_NEAR(rect.at(2).get<double>(), he.x, 0.05);
  EXPECT_NEAR(rect.at(3).get<double>(), he.y, 0.05);

  auto phantom = makePhantom("scroll");
  ASSERT_TRUE(phantom.ok());
  Shell shell = Shell::build(phantom->mesh, 1.0, 1.0);
  const glm::dvec2 lo = glm::min(glm::dvec2(rect.at(0).get<double>(), rect.at(1).get<double>()),
                                 glm::dvec2(rect.at(2).get<double>(), rect.at(3).get<double>()));
  const glm::dvec2 hi = glm::max(glm::dvec2(rect.at(0).get<double>(), rect.at(1).get<double>()),
                                 glm::dvec2(rect.at(2).get<double>(), rect.at(3).get<double>()));
  interaction::SelectionMask inside(shell.vertexCount(), 0);
  std::size_t n = 0;
  for (std::size_t i = 0; i < shell.vertexCount(); ++i) {
    const glm::dvec3& p = shell.mesh.flat[i];
    inside[i] = p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y;
    n += inside[i];
  }
  EXPECT_GT(n, 500u);
  EXPECT_EQ(dragged, n) << r.err;
  const auto expanded = interaction::expandSelection(shell, inside, 0.0, 2.0);
  const std::size_t m = std::size_t(
      std::count_if(expanded.begin(), expanded.end(), [](std::uint8_t x) { return x != 0; }));
  EXPECT_GT(m, n);
  EXPECT_EQ(s.at("count").get<std::size_t>(), m);
  const auto box = interaction::selectionBox(shell, expanded);
  ASSERT_TRUE(box.has_value());
  EXPECT_LT(glm::length(vec3Of(s.at("box").at("lo")) - box->lo), 1e-9);
  EXPECT_LT(glm::length(vec3Of(s.at("box").at("hi")) - box->hi), 1e-9);
  // The miniature's crop box (the tablet's -v line, 2 decimals): set twice,
  // when the drag was let go and after expand (not on every frame of the
  // drag); the last one is the expanded selection's box.
  int crops = 0;
  for (auto p = r.err.find("xr: tablet crop box"); p != std::string::npos;
       p = r.err.find("xr: tablet crop box", p + 1))
    ++crops;
  EXPECT_EQ(crops, 2) << r.err;
  const auto c = r.err.rfind("xr: tablet crop box (");
  ASSERT_NE(c, std::string::npos);
  glm::dvec3 clo, chi;
  ASSERT_EQ(std::sscanf(r.err.c_str() + c, "xr: tablet crop box (%lf, %lf, %lf) - (%lf, %lf, %lf)",
                        &clo.x, &clo.y, &clo.z, &chi.x, &chi.y, &chi.z),
            6);
  EXPECT_LT(glm::length(clo - box->lo), 0.01);
  EXPECT_LT(glm::length(chi - box->hi), 0.01);
  // ... and it reached the frame: the captured (last) frame's miniature is
  // cropped to exactly that box.
  const json& mini = v.at("miniature");
  ASSERT_TRUE(mini.at("visible").get<bool>()) << mini.dump();
  ASSERT_TRUE(mini.contains("crop")) << mini.dump();
  EXPECT_LT(glm::length(vec3Of(mini.at("crop").at("lo")) - box->lo), 1e-9) << mini.dump();
  EXPECT_LT(glm::length(vec3Of(mini.at("crop").at("hi")) - box->hi), 1e-9) << mini.dump();
  // The tablet shows the last GPU time: measured (timestamps) by the last frame.
  EXPECT_GT(v.at("gpu_ms_last").get<double>(), 0.0);
  std::printf("[ xr tablet ] the drag selected %zu vertices, expand [0, 2] mm made %zu\n", n, m);
}

}  // namespace

}  // namespace thinvol::test

namespace thinvol::test {
namespace {

// A soak of the interactions a user repeats: a stroke (the trigger held,
// with the right hand aimed at the panel, until the app paints and 0.3 s
// more), its undo (the tablet's
// "undo" button, 18th row: (26, 378)), a grab (squeeze, 3 cm there and
// back), for THINVOL_SOAK_SECONDS (default 30; docs/reliability.md records
// a 20-minute run). Resident memory, sampled after each cycle, stays within
// ±5 % of its value at the end of the first third; the run ends cleanly
// with no validation message. With the world-in-miniature (the default):
// its composite once grew RSS by ~1.5 MB per frame on lavapipe (a shader
// variant per frame, see CompositePass.cpp).
TEST_F(XrTablet, SoakOfStrokesUndoAndGrabsHoldsMemoryFlat) {
  SKIP_WITHOUT_MONADO();
  double seconds = 30.0;
  if (const char* e = std::getenv("THINVOL_SOAK_SECONDS")) seconds = std::max(10.0, std::atof(e));
  TabletRun run(dir);
  ASSERT_TRUE(run.spawned());
  ASSERT_TRUE(run.started(120)) << run.err();
  const RemotePose panel = [] {
    RemotePose p;
    p.position = {0.0f, 1.6f, -0.4f};
    return p;
  }();
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  std::vector<std::pair<double, std::uint64_t>> samples;
  int cycles = 0;
  bool ok = true;
  while (ok && elapsed() < seconds) {
    ++cycles;
    run.edit([&](RemoteController& r) { r.pose = panel; });
    TabletRun::sleepS(0.2);
    // Held until the app says it paints (a loaded machine may stall a
    // frame for longer than a fixed hold), then a little more.
    run.trigger(true);
    ok = run.waitForCount("xr: painting", cycles, 30);
    TabletRun::sleepS(0.3);
    run.trigger(false);
    ok = ok && run.waitForCount("xr: stroke ", cycles, 30) &&
         run.click(26, 378, "") && run.waitForCount("xr: tablet undo", cycles, 30);
    if (!ok) break;
    run.edit([&](RemoteController& r) {
      r.pose = panel;
      r.squeeze = 1.0f;
    });
    ok = run.waitForCount("xr: grab\n", cycles, 30);
    for (int k = 0; ok && k <= 20; ++k) {
      const float d = 0.03f * float(k <= 10 ? k : 20 - k) / 10.0f;
      run.edit([&](RemoteController& r) { r.pose.position.x = panel.position.x + d; });
      TabletRun::sleepS(0.02);
    }
    // The hand back where it started for a few frames before the release:
    // the panel keeps the pose of the last grabbed frame, so a release seen
    // with the hand still out would move it a little every cycle (after
    // ~36 cycles the brush no longer met the sheet).
    TabletRun::sleepS(0.3);
    run.edit([](RemoteController& r) { r.squeeze = 0.0f; });
    ok = ok && run.waitForCount("xr: grab released", cycles, 30);
    samples.emplace_back(elapsed(), run.rss());
    if (std::getenv("THINVOL_SOAK_TRACE"))
      std::printf("[ xr soak ] %.1f s: %.1f MiB\n", samples.back().first,
                  double(samples.back().second) / 1048576.0);
  }
  const XrRun r = run.finish();
  ASSERT_TRUE(ok) << "the app never said " << run.failedStep << ":\n" << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  expectNoValidationMessages(r);
  ASSERT_GE(samples.size(), 4u);
  std::uint64_t reference = 0, lo = ~std::uint64_t(0), hi = 0;
  for (const auto& [t, bytes] : samples) {
    if (t < seconds / 3.0) {
      reference = bytes;
      continue;
    }
    if (!reference) reference = bytes;
    lo = std::min(lo, bytes);
    hi = std::max(hi, bytes);
  }
  const double mib = 1048576.0;
  std::printf("[ xr soak ] %.0f s, %d cycles (stroke, undo, grab): RSS %.1f MiB after the first "
              "third, %.1f .. %.1f MiB after\n",
              elapsed(), cycles, double(reference) / mib, double(lo) / mib, double(hi) / mib);
  EXPECT_LE(double(hi), 1.05 * double(reference));
  EXPECT_GE(double(lo), 0.95 * double(reference));
}

}  // namespace
}  // namespace thinvol::test
