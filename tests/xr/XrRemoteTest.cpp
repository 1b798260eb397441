// `thinvol xr` driven by Monado's remote driver: a client written here moves
// the right controller through one session, each step waiting for the app's
// -v line that says it saw the previous one (so a slow, loaded CPU only
// makes the test longer, never wrong):
//   aimed at the panel from P0, trigger held       → "xr: painting", then a
//                                                    second, released → "xr: stroke 1"
//   squeeze at P0                                  → "xr: grab"; move to
//                                                    P1 = P0 + (0.10, 0.05, 0) m over 1 s,
//                                                    hold 2 s, release → "xr: grab released"
//   A (thumbstick x = 1), A (thumbstick y = −1), B → "xr: tool ..." each; held
//                                                    1 s more, released for 2 s
//   left thumbstick forward twice, left A          → "xr: layer +1 voxel" x2,
//                                                    "xr: layer -1 voxel"
// then SIGTERM, which ends the session cleanly and saves it. The saved ray
// lengths changed where the brush cone (from P0, the initial panel pose)
// has weight and nowhere else; the panel moved by P1 − P0; three tool steps
// (both + → both − → front + → both −); strength up, cone narrower; every
// vertex's slab offset one voxel deeper.
#include <atomic>
#include <mutex>
#include <set>

#include "RemoteClient.hpp"
#include "XrTestUtil.hpp"
#include "interaction/Brush.hpp"
#include "interaction/Session.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::test {

namespace {

using Clock = std::chrono::steady_clock;

const RemoteVec3 kP0{0.0f, 1.6f, -0.4f};  // tracking origin; LOCAL is 1.6 m up
const RemoteVec3 kP1{0.10f, 1.65f, -0.4f};

// The state the client sends: HMD at the origin 1.6 m up, left hand idle,
// right hand at P0 pointing along -z (at the panel), nothing pressed.
RemoteData restState() {
  RemoteData d;
  d.head.center.position = {0.0f, 1.6f, 0.0f};
  d.left.pose.position = {-0.2f, 1.3f, -0.5f};
  d.right.pose.position = kP0;
  return d;
}

class XrRemote : public XrTestDir {};

TEST_F(XrRemote, ControllerPaintsGrabsAndCyclesTools) {
  SKIP_WITHOUT_MONADO();
  const fs::path session = dir / "session", cap = dir / "capture";
  const fs::path outFile = dir / "out.txt", errFile = dir / "err.txt";
  const RemotePort port = remoteDriverPort(dir / "xdg");
  const std::string cmd = "exec " + xrEnvironment(Driver::Remote) + " " + port.env + " " +
                          commandLine({"-v", "xr", "--demo", "scroll", "--eye-size", "32x24",
                                       "--session", session.string(), "--capture", cap.string()}) +
                          " </dev/null >" + quote(outFile.string()) + " 2>" +
                          quote(errFile.string());
  const pid_t pid = spawnShell(cmd);
  ASSERT_GE(pid, 0);

  // The sender: connects as soon as the runtime listens, then sends the
  // current state every 10 ms.
  std::mutex stateMutex;
  RemoteData state = restState();
  auto edit = [&](auto f) {
    std::lock_guard<std::mutex> lock(stateMutex);
    f(state.right);
  };
  std::atomic<bool> stop{false}, connected{false};
  std::thread sender([&] {
    RemoteClient c;
    while (!stop && !c.connect(port.port))
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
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

  // The script. waitFor: the app's stderr holds `needle` `count` times.
  int status = 0;
  bool exited = false;
  std::string failedStep;
  auto waitFor = [&](const std::string& needle, int count, double seconds) {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(seconds));
    while (Clock::now() < until) {
      const std::string err = slurpFile(errFile);
      int n = 0;
      for (std::size_t p = err.find(needle); p != std::string::npos; p = err.find(needle, p + 1))
        ++n;
      if (n >= count) return true;
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (failedStep.empty()) failedStep = needle + " x" + std::to_string(count);
    return false;
  };
  auto sleepS = [](double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); };
  bool ok =
      waitFor("-> XR_SESSION_STATE_FOCUSED", 1, 120) && waitFor("xr: first frame rendered", 1, 120);
  if (ok) {  // paint
    edit([](RemoteController& r) {
      r.trigger = 1.0f;
      r.triggerClick = r.triggerTouch = true;
    });
    ok = waitFor("xr: painting", 1, 30);
    sleepS(1.0);
    edit([](RemoteController& r) {
      r.trigger = 0.0f;
      r.triggerClick = r.triggerTouch = false;
    });
    ok = ok && waitFor("xr: stroke 1", 1, 30);
  }
  if (ok) {  // grab and move
    edit([](RemoteController& r) { r.squeeze = 1.0f; });
    ok = waitFor("xr: grab\n", 1, 30);
    for (int k = 1; ok && k <= 50; ++k) {
      const float a = k / 50.0f;
      edit([&](RemoteController& r) {
        r.pose.position = {kP0.x + a * (kP1.x - kP0.x), kP0.y + a * (kP1.y - kP0.y), kP0.z};
      });
      sleepS(0.02);
    }
    sleepS(2.0);
    edit([](RemoteController& r) { r.squeeze = 0.0f; });
    ok = ok && waitFor("xr: grab released", 1, 30);
  }
  for (int k = 1; ok && k <= 3; ++k) {  // A, A, B with the thumbstick
    edit([&](RemoteController& r) {
      r.aClick = k < 3;
      r.bClick = k == 3;
      r.thumbstick[0] = k == 1 ? 1.0f : 0.0f;
      r.thumbstick[1] = k == 2 ? -1.0f : 0.0f;
    });
    ok = waitFor("xr: tool ", k, 30);
    sleepS(1.0);
    edit([](RemoteController& r) {
      r.aClick = r.bClick = false;
      r.thumbstick[0] = r.thumbstick[1] = 0.0f;
    });
    sleepS(2.0);
  }
  // The left hand steps the layer: its thumbstick flicked forward twice
  // (deeper), then its lower face button (A: shallower).
  auto editLeft = [&](auto f) {
    std::lock_guard<std::mutex> lock(stateMutex);
    f(state.left);
  };
  for (int k = 1; ok && k <= 2; ++k) {
    editLeft([](RemoteController& l) { l.thumbstick[1] = 1.0f; });
    ok = waitFor("xr: layer +1 voxel", k, 30);
    sleepS(0.5);
    editLeft([](RemoteController& l) { l.thumbstick[1] = 0.0f; });
    sleepS(1.0);
  }
  if (ok) {
    editLeft([](RemoteController& l) { l.aClick = true; });
    ok = waitFor("xr: layer -1 voxel", 1, 30);
    sleepS(0.5);
    editLeft([](RemoteController& l) { l.aClick = false; });
    sleepS(1.0);
  }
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

  // Tools: A, A, B from "both +".
  const json v = readJson(cap / "views.json");
  EXPECT_EQ(v.at("tool").at("changes").get<int>(), 3) << v.dump(2);
  // Projection, floor, the panel's labels, the laser ray and the tablet
  // card; the miniature is in the eyes (the projection layer).
  EXPECT_EQ(v.at("layers").get<int>(), 5);
  EXPECT_TRUE(v.at("panel_labels").at("shown").get<bool>());
  EXPECT_TRUE(v.at("miniature").at("visible").get<bool>());
  EXPECT_EQ(v.at("tool").at("tool").get<std::string>(), "both");
  EXPECT_EQ(v.at("tool").at("sign").get<int>(), -1);
  // Full deflection for about a second: at most doubled / halved (frames
  // longer than 0.1 s count as 0.1 s), and clearly moved. The release reaches
  // the runtime up to ~0.2 s late on a loaded machine (seen: 1.1 s held under
  // ctest -j2), hence 15 % and not less.
  const double strength = v.at("tool").at("strength").get<double>();
  const double angle = v.at("tool").at("angle_deg").get<double>();
  EXPECT_GT(strength, 2.1);
  EXPECT_LT(strength, 4.0 * 1.15);
  EXPECT_LT(angle, 2.5 / 1.05);
  EXPECT_GT(angle, 1.25 / 1.15);

  // Grab: the panel moved rigidly with the grip, by P1 - P0.
  const glm::dmat4 T0 = matrixOf(v.at("panel").at("initial_T_local_flat_column_major"));
  const glm::dmat4 T1 = matrixOf(v.at("panel").at("T_local_flat_column_major"));
  const glm::dvec3 moved = glm::dvec3(T1[3]) - glm::dvec3(T0[3]);
  const glm::dvec3 want(kP1.x - kP0.x, kP1.y - kP0.y, kP1.z - kP0.z);
  EXPECT_LT(glm::length(moved - want), 1e-5) << moved.x << " " << moved.y << " " << moved.z;
  EXPECT_LT(glm::length(glm::dmat3(T1)[0] - glm::dmat3(T0)[0]), 1e-6);  // no rotation
  EXPECT_FALSE(v.at("panel").at("grabbing").get<bool>());

  // Paint: the LOCAL position of P0 from the app's own report of P1.
  const PoseJ aim = poseOf(v.at("hands").at("right_aim"));
  const glm::dvec3 originLocal =
      aim.position - glm::dvec3(kP1.x, kP1.y, kP1.z) + glm::dvec3(kP0.x, kP0.y, kP0.z);
  const glm::dmat4 T_flat_local = glm::inverse(T0);
  interaction::PointerRay ray;
  ray.origin = glm::dvec3(T_flat_local * glm::dvec4(originLocal, 1.0));
  ray.direction = glm::dvec3(T_flat_local * glm::dvec4(0, 0, -1, 0));
  interaction::BrushShape cone;  // 2.5°, the default

  auto data = interaction::loadSession(session);
  ASSERT_TRUE(data.ok()) << data.error().message();
  auto phantom = makePhantom("scroll");
  ASSERT_TRUE(phantom.ok());
  const auto& flat = phantom->mesh.flat;
  ASSERT_EQ(data->front.size(), flat.size());
  const double f0 = data->settings.front, b0 = data->settings.back;
  std::size_t changed = 0, inCone = 0, strong = 0;
  for (std::size_t i = 0; i < flat.size(); ++i) {
    const double w = interaction::brushWeight(ray, cone, flat[i]);
    const bool c = data->front[i] != f0 || data->back[i] != b0;
    if (w > 0.0) ++inCone;
    if (c) {
      ++changed;
      EXPECT_GT(w, 0.0) << "vertex " << i << " changed outside the cone";
      EXPECT_GT(data->front[i], f0) << i;  // tool both +: both grew
      EXPECT_GT(data->back[i], b0) << i;
    }
    if (w > 0.3) {
      ++strong;
      EXPECT_TRUE(c) << "vertex " << i << " (weight " << w << ") did not change";
    }
  }
  EXPECT_GT(strong, 0u);
  EXPECT_GT(changed, 0u);
  EXPECT_EQ(data->settings.tool.sign, -1);  // the tool in use is saved
  // Two steps deeper, one back: every vertex's offset is one voxel of the
  // smallest spacing; the strokes' lengths are untouched by it.
  const double voxel = phantom->volume.minSpacing();
  ASSERT_EQ(data->offset.size(), flat.size());
  for (std::size_t i = 0; i < flat.size(); ++i) ASSERT_NEAR(data->offset[i], voxel, 1e-6) << i;
  std::printf("[ xr remote ] %zu vertices changed, %zu in the cone, %zu of weight > 0.3\n", changed,
              inCone, strong);
}

}  // namespace

}  // namespace thinvol::test
