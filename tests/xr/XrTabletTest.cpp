// The tablet on Monado's remote driver: the left controller holds it, the
// right one aims at two of its widgets, placed from the panel's layout under
// Dear ImGui's default style (ProggyClean 13 px, 7 px per character; window
// padding 8, frame padding 4 x 3, item spacing 8 x 4, inner spacing 4):
//   "context view" checkbox: the 3rd row, y 48..67 → (40, 57)
//   "decrease" radio button: the 15th row, y 300..319, x 95..174 → (140, 309)
// (rows: View, mode, context view, perspective, reset camera, TF min, TF
// max, iso, step, front, back, separator (5 px), Brush, tool, the radio
// buttons). Each click is the trigger held 1 s with the ray on the tablet;
// the app acknowledges with -v lines. Then SIGTERM: the saved session has
// tool both −, no ray length changed (the trigger did not paint), and the
// last frame has no miniature.
#include <atomic>
#include <mutex>

#include "RemoteClient.hpp"
#include "XrTablet.hpp"
#include "XrTestUtil.hpp"
#include "interaction/Session.hpp"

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

class XrTablet : public XrTestDir {};

TEST_F(XrTablet, AimAndTriggerClickThePanelsWidgets) {
  SKIP_WITHOUT_MONADO();
  const fs::path session = dir / "session", cap = dir / "capture";
  const fs::path outFile = dir / "out.txt", errFile = dir / "err.txt";
  const std::string cmd = "exec " + xrEnvironment(Driver::Remote) + " " +
                          commandLine({"-v", "xr", "--demo", "scroll", "--eye-size", "32x24",
                                       "--session", session.string(), "--capture", cap.string()}) +
                          " </dev/null >" + quote(outFile.string()) + " 2>" +
                          quote(errFile.string());
  const pid_t pid = spawnShell(cmd);
  ASSERT_GE(pid, 0);
  std::mutex stateMutex;
  RemoteData state;
  state.head.center.position = {0.0f, 1.6f, 0.0f};
  state.left.pose.position = {float(kLeft.x), float(kLeft.y), float(kLeft.z)};
  state.right.pose = aimAt(40, 57);
  auto edit = [&](auto f) {
    std::lock_guard<std::mutex> lock(stateMutex);
    f(state.right);
  };
  std::atomic<bool> stop{false}, connected{false};
  std::thread sender([&] {
    RemoteClient c;
    while (!stop && !c.connect()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    connected = !stop.load();
    while (!stop) {
      RemoteData d;
      {
        std::lock_guard<std::mutex> lock(stateMutex);
        d = state;
      }
      if (!c.send(d)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  int status = 0;
  bool exited = false;
  std::string failedStep;
  auto waitFor = [&](const std::string& needle, double seconds) {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(seconds));
    while (Clock::now() < until) {
      if (slurpFile(errFile).find(needle) != std::string::npos) return true;
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (failedStep.empty()) failedStep = needle;
    return false;
  };
  auto sleepS = [](double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); };
  auto click = [&](const std::string& ack) {
    sleepS(1.0);  // hover first
    edit([](RemoteController& r) {
      r.trigger = 1.0f;
      r.triggerClick = r.triggerTouch = true;
    });
    sleepS(1.0);
    edit([](RemoteController& r) {
      r.trigger = 0.0f;
      r.triggerClick = r.triggerTouch = false;
    });
    return waitFor(ack, 30);
  };
  bool ok = waitFor("-> XR_SESSION_STATE_FOCUSED", 120) && waitFor("xr: first frame rendered", 120);
  ok = ok && click("xr: tablet miniature off");
  if (ok) {
    edit([](RemoteController& r) { r.pose = aimAt(140, 309); });
    ok = click("xr: tablet tool both -");
  }
  sleepS(1.0);
  if (!exited) {
    ::kill(pid, SIGTERM);
    const auto until = Clock::now() + std::chrono::seconds(60);
    while (!exited && Clock::now() < until) {
      exited = ::waitpid(pid, &status, WNOHANG) == pid;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  stop = true;
  sender.join();
  XrRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurpFile(outFile);
  r.err = slurpFile(errFile);
  ASSERT_TRUE(connected) << r.err;
  ASSERT_TRUE(ok) << "the app never said " << failedStep << ":\n" << r.err;
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expectNoValidationMessages(r);
  EXPECT_EQ(r.err.find("xr: painting"), std::string::npos) << r.err;

  const json v = readJson(cap / "views.json");
  // Projection, floor, laser and tablet; the miniature (in the eyes) is off.
  EXPECT_EQ(v.at("layers").get<int>(), 4);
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

  auto data = interaction::loadSession(session);
  ASSERT_TRUE(data.ok()) << data.error().message();
  EXPECT_EQ(data->settings.tool.sign, -1);
  for (std::size_t i = 0; i < data->front.size(); ++i) {
    ASSERT_EQ(data->front[i], data->settings.front) << i;
    ASSERT_EQ(data->back[i], data->settings.back) << i;
  }
}

}  // namespace

}  // namespace thinvol::test
