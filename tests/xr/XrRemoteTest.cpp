// `thinvol xr` driven by Monado's remote driver: a client written here moves
// the right controller. One session, scripted in time from the moment the
// app reports FOCUSED:
//   0.0–1.5 s  aimed at the panel, trigger held       → paints (tool both +)
//   1.5–2.5 s  squeeze at P0                          → grab starts
//   2.5–3.5 s  squeeze, moving to P1 = P0 + (0.10, 0.05, 0) m → the panel follows
//   3.5–4.0 s  squeeze at P1, then released
//   A, A, B    (1 s presses, 1 s apart: a loaded CPU may
//              sync the actions only every 0.5 s)      → tool both −
//   thumbstick x = 1 for 1 s, then y = −1 for 1 s     → strength up, cone narrower
// then SIGTERM, which ends the session cleanly and saves it. The saved ray
// lengths changed where the brush cone (from P0, the initial panel pose)
// has weight and nowhere else; the panel moved by P1 − P0; three tool steps.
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

RemoteData scripted(double t) {
  RemoteData d;
  d.head.center.position = {0.0f, 1.6f, 0.0f};
  d.left.pose.position = {-0.2f, 1.3f, -0.5f};
  RemoteController& r = d.right;
  r.pose.position = kP0;
  if (t < 0.0) return d;
  if (t < 1.5) {
    r.trigger = 1.0f;
    r.triggerClick = r.triggerTouch = true;
  } else if (t < 4.0) {
    r.squeeze = 1.0f;
    const float a = float(std::clamp((t - 2.5) / 1.0, 0.0, 1.0));
    r.pose.position = {kP0.x + a * (kP1.x - kP0.x), kP0.y + a * (kP1.y - kP0.y), kP0.z};
  } else {
    r.pose.position = kP1;
  }
  // Thumbstick: strength up, then the cone narrower.
  if (t >= 4.0 && t < 5.0) r.thumbstick[0] = 1.0f;
  if (t >= 6.0 && t < 7.0) r.thumbstick[1] = -1.0f;
  r.aClick = (t >= 4.0 && t < 5.0) || (t >= 6.0 && t < 7.0);
  r.bClick = t >= 8.0 && t < 9.0;
  return d;
}
constexpr double kScriptEnd = 9.6;

class XrRemote : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::temp_directory_path() /
          (std::string("thinvol-xr-") + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir);
  }
};

TEST_F(XrRemote, ControllerPaintsGrabsAndCyclesTools) {
  SKIP_WITHOUT_MONADO();
  const fs::path session = dir / "session", cap = dir / "capture";
  const fs::path outFile = dir / "out.txt", errFile = dir / "err.txt";
  const std::string cmd = "exec " + xrEnvironment(Driver::Remote) + " " +
                          commandLine({"-v", "xr", "--demo", "scroll", "--eye-size", "32x24",
                                       "--session", session.string(), "--capture", cap.string()}) +
                          " </dev/null >" + quote(outFile.string()) + " 2>" +
                          quote(errFile.string());
  pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }

  // The client: connect as soon as the runtime listens, then play the
  // script (t < 0 until the app is focused).
  std::atomic<bool> stop{false}, connected{false};
  std::atomic<long long> focusedAt{-1};  // steady_clock ticks
  std::thread client([&] {
    RemoteClient c;
    while (!stop && !c.connect()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    connected = !stop.load();
    while (!stop) {
      const long long f = focusedAt;
      const double t =
          f < 0
              ? -1.0
              : std::chrono::duration<double>(Clock::now().time_since_epoch() - Clock::duration(f))
                    .count();
      if (!c.send(scripted(t))) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });

  int status = 0;
  bool exited = false;
  const auto start = Clock::now();
  while (!exited && Clock::now() - start < std::chrono::seconds(120)) {
    exited = ::waitpid(pid, &status, WNOHANG) == pid;
    if (exited) break;
    if (focusedAt < 0 &&
        slurpFile(errFile).find("-> XR_SESSION_STATE_FOCUSED") != std::string::npos)
      focusedAt = Clock::now().time_since_epoch().count();
    if (focusedAt >= 0 && Clock::now().time_since_epoch() - Clock::duration(focusedAt.load()) >
                              std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(kScriptEnd))) {
      ::kill(pid, SIGTERM);
      exited = ::waitpid(pid, &status, 0) == pid;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  stop = true;
  client.join();
  XrRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurpFile(outFile);
  r.err = slurpFile(errFile);
  ASSERT_TRUE(connected) << r.err;
  ASSERT_GE(focusedAt.load(), 0) << "never focused:\n" << r.err;
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expectNoValidationMessages(r);

  // Tools: A, A, B from "both +".
  const json v = readJson(cap / "views.json");
  EXPECT_EQ(v.at("tool").at("changes").get<int>(), 3) << v.dump(2);
  // Projection, floor, miniature, the laser ray and the tablet card.
  EXPECT_EQ(v.at("layers").get<int>(), 5);
  EXPECT_EQ(v.at("tool").at("tool").get<std::string>(), "both");
  EXPECT_EQ(v.at("tool").at("sign").get<int>(), -1);
  // Full deflection for about a second: at most doubled / halved (frames
  // longer than 0.1 s count as 0.1 s), and clearly moved.
  const double strength = v.at("tool").at("strength").get<double>();
  const double angle = v.at("tool").at("angle_deg").get<double>();
  EXPECT_GT(strength, 2.1);
  EXPECT_LT(strength, 4.0 * 1.05);
  EXPECT_LT(angle, 2.5 / 1.05);
  EXPECT_GT(angle, 1.25 / 1.05);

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
  std::printf("[ xr remote ] %zu vertices changed, %zu in the cone, %zu of weight > 0.3\n", changed,
              inCone, strong);
}

}  // namespace

}  // namespace thinvol::test
