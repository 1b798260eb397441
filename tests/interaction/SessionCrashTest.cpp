// Issue 4: "a child process killed with SIGKILL in the middle of saving
// leaves the previous session loadable and intact". A forked child saves
// large sessions in a loop, each with its own value everywhere, and reports
// each completed save through a pipe; the parent kills it at a random moment,
// then the folder must load and hold exactly the last reported save or the
// one that was in flight — never a mix, never a failure.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <thread>

#include "SessionTestUtil.hpp"

namespace thinvol::test {

namespace {

// The state of save number k: every front k, every back k + 0.5, vertex 0
// of M_curv lifted by k / 1024 (exact in float), so each file tells k.
void setState(Shell& shell, const glm::dvec3& base0, std::int64_t k) {
  std::fill(shell.front.begin(), shell.front.end(), double(k));
  std::fill(shell.back.begin(), shell.back.end(), double(k) + 0.5);
  shell.mesh.curved[0] = base0 + glm::dvec3(0, 0, double(k) / 1024.0);
}

// The k a loaded session holds, or -1 if its files disagree.
std::int64_t stateOf(const interaction::SessionData& d, const glm::dvec3& base0) {
  const double k = d.front[0];
  for (std::size_t v = 0; v < d.front.size(); ++v)
    if (d.front[v] != k || d.back[v] != k + 0.5) return -1;
  if (d.curved[0] != asFloat(base0 + glm::dvec3(0, 0, k / 1024.0))) return -1;
  return std::int64_t(k);
}

class SessionCrash : public ScratchDir {};

TEST_F(SessionCrash, SigkillDuringSaveLeavesACompleteSession) {
  Shell shell = bumpyShell(220, 200);  // 44 k vertices: a save takes a few ms
  const glm::dvec3 base0 = shell.mesh.curved[0];
  interaction::SessionSettings settings = unusualSettings();
  const fs::path session = dir / "session";
  setState(shell, base0, 0);
  auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(interaction::saveSession(session, settings, shell).ok());
  const double saveMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  std::mt19937 rng(20240611);
  // Kill anywhere from the first save's start to a few saves in.
  std::uniform_real_distribution<double> delayMs(0.0, 3.0 * std::max(saveMs, 1.0));
  std::int64_t last = 0;  // the last save known complete
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(4);
  for (int round = 0; round < 20 && std::chrono::steady_clock::now() < deadline; ++round) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      // Child: no gtest, no exceptions out, no exit handlers.
      ::close(fds[0]);
      try {
        for (std::int64_t k = last + 1; k < last + 100000; ++k) {
          setState(shell, base0, k);
          if (!interaction::saveSession(session, settings, shell).ok()) ::_exit(3);
          if (::write(fds[1], &k, sizeof k) != ssize_t(sizeof k)) ::_exit(4);
        }
      } catch (...) {
        ::_exit(5);
      }
      ::_exit(0);
    }
    ::close(fds[1]);
    // Round 0 waits long enough for saves to complete, so the test always
    // moves past the first state; the others kill at random.
    double wait = round == 0 ? 4.0 * saveMs + 20.0 : delayMs(rng);
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(wait));
    ::kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "child ended on its own, status " << status;
    std::int64_t reported = last, k = 0;
    while (::read(fds[0], &k, sizeof k) == ssize_t(sizeof k)) reported = k;
    ::close(fds[0]);

    auto data = interaction::loadSession(session);
    ASSERT_TRUE(data.ok()) << "round " << round << ": " << data.error().message();
    std::int64_t loaded = stateOf(*data, base0);
    // The save reported last, or the one in flight if it got past its commit.
    ASSERT_TRUE(loaded == reported || loaded == reported + 1)
        << "round " << round << ": loaded " << loaded << ", last reported " << reported;
    last = loaded;
  }
  // The test means something only if the children got saves done.
  EXPECT_GT(last, 0) << "no save ever completed before a kill";
}

}  // namespace

}  // namespace thinvol::test
