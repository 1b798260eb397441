// SIGKILL of `thinvol xr` while it saves, on Monado's remote driver: each
// round continues the same session, holds the trigger with the right
// controller aimed at the panel (tool "both +": lengths only grow), then
// after 0.3–1.5 s of painting sends SIGTERM (the session's exit save
// starts) and SIGKILL 0–250 ms later, inside that save or around it. After
// every kill the session loads and its lengths are at least the previous
// round's everywhere: the last or the previous save, never a mix or a step
// back. Rounds: THINVOL_KILL_ROUNDS (default 3; docs/reliability.md
// records a run of 50). The first and the last round end with their exit
// save complete: the session exists, and the last round's painting shows.
#include <atomic>
#include <mutex>
#include <random>

#include "RemoteClient.hpp"
#include "SessionMonotone.hpp"
#include "XrTestUtil.hpp"

namespace thinvol::test {

namespace {

using Clock = std::chrono::steady_clock;

class XrKill : public XrTestDir {};

TEST_F(XrKill, SigkillDuringTheExitSaveLeavesTheLastOrThePreviousSave) {
  SKIP_WITHOUT_MONADO();
  int rounds = 3;
  if (const char* r = std::getenv("THINVOL_KILL_ROUNDS")) rounds = std::max(1, std::atoi(r));
  const fs::path session = dir / "session", errFile = dir / "err.txt";
  std::mt19937 rng(1812);
  std::uniform_real_distribution<double> paint(0.3, 1.5), after(0.0, 0.25);
  SessionMonotone monotone;
  for (int k = 0; k < rounds; ++k) {
    SCOPED_TRACE("round " + std::to_string(k));
    const RemotePort port = remoteDriverPort(dir / ("xdg" + std::to_string(k)));
    std::vector<std::string> args = {"-v", "xr", "--eye-size", "32x24", "--session",
                                     session.string()};
    if (k == 0) args.insert(args.end(), {"--demo", "scroll"});
    const pid_t pid = spawnShell("exec " + xrEnvironment(Driver::Remote) + " " + port.env + " " +
                                 commandLine(args) + " </dev/null >/dev/null 2>" +
                                 quote(errFile.string()));
    ASSERT_GE(pid, 0);
    // The client: HMD at the origin 1.6 m up, the right hand 0.4 m in front
    // of the panel's centre aiming at it, the trigger held from the start.
    std::atomic<bool> stop{false};
    std::thread sender([&] {
      RemoteData d;
      d.head.center.position = {0.0f, 1.6f, 0.0f};
      d.left.pose.position = {-0.2f, 1.3f, -0.5f};
      d.right.pose.position = {0.0f, 1.6f, -0.4f};
      d.right.trigger = 1.0f;
      d.right.triggerClick = d.right.triggerTouch = true;
      RemoteClient c;
      while (!stop && !c.connect(port.port)) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      while (!stop && c.send(d)) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    });
    bool painting = false;
    for (const auto until = Clock::now() + std::chrono::seconds(120);
         !painting && Clock::now() < until;) {
      painting = slurpFile(errFile).find("xr: painting") != std::string::npos;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    int status = 0;
    bool reaped = false;
    if (painting) {
      std::this_thread::sleep_for(std::chrono::duration<double>(paint(rng)));
      ::kill(pid, SIGTERM);
      // The first round saves in full (the session exists from then on), and
      // the last (its painting must show).
      const bool full = k == 0 || k == rounds - 1;
      for (const auto until = Clock::now() + std::chrono::seconds(60);
           full && !reaped && Clock::now() < until;) {
        reaped = ::waitpid(pid, &status, WNOHANG) == pid;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(after(rng)));
    }
    if (!reaped) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
    }
    stop = true;
    sender.join();
    ASSERT_TRUE(painting) << "the app never painted:\n" << slurpFile(errFile);

    ASSERT_TRUE(monotone.check(session));
  }
  std::printf("[ xr kill ] %d rounds: every session loaded, none stepped back; %d grew since the "
              "previous round, %d kills left a save in progress\n",
              rounds, monotone.grown, monotone.insideSave);
  if (rounds > 1) {
    EXPECT_GT(monotone.grown, 0) << "no round's painting was saved";
  }
}

}  // namespace

}  // namespace thinvol::test
