// SIGKILL of the desktop window while it saves: each round continues the
// same session, paints with "both +" (lengths only grow) while pressing S
// (save) every ~60 ms, and is killed 0.4–1.6 s into the painting, 0–150 ms
// after a last S (while that save runs, when the kill lands in it). After every kill the session loads, and its lengths are at
// least the previous round's everywhere: a kill leaves the last or the
// previous save, never a mix or a step back. Rounds: THINVOL_KILL_ROUNDS
// (default 6; docs/reliability.md records a run of 50). How many kills
// landed inside a save shows as the commit protocol's leftovers
// (.session.tmp*, .curved.tmp*, .ray_lengths.tmp*) found before the load.
#include <random>

#include "DesktopFixture.hpp"
#include "SessionMonotone.hpp"

namespace thinvol::test {
namespace {

std::string firstLine(const std::string& cmd) {
  std::string out;
  if (FILE* f = popen(cmd.c_str(), "r")) {
    char buf[256];
    if (std::fgets(buf, sizeof buf, f)) out = buf;
    pclose(f);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

TEST_F(DesktopTest, SigkillWhileSavingLeavesTheLastOrThePreviousSave) {
  if (!onPath("xdotool")) GTEST_SKIP() << "xdotool is not installed";
  int rounds = 6;
  if (const char* r = std::getenv("THINVOL_KILL_ROUNDS")) rounds = std::max(1, std::atoi(r));
  const fs::path session = dir / "session";
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> moment(0.4, 1.6), after(0.0, 0.15);
  SessionMonotone monotone;
  for (int k = 0; k < rounds; ++k) {
    SCOPED_TRACE("round " + std::to_string(k));
    const fs::path ready = dir / ("ready" + std::to_string(k) + ".json");
    std::vector<std::string> args = {THINVOL_BINARY,    "desktop", "--session", session.string(),
                                     "--size",          "320",     "--fit",     "--brush-radius",
                                     "40",              "--ready-file", ready.string()};
    if (k == 0) args.insert(args.begin() + 2, {"--demo", "scroll"});
    Child app = spawn(args, dir / "stdout.txt", dir / "stderr.txt");
    for (int i = 0; i < 1200 && !fs::exists(ready); ++i) std::this_thread::sleep_for(50ms);
    ASSERT_TRUE(fs::exists(ready)) << slurp(dir / "stderr.txt");
    const auto geometry = nlohmann::json::parse(slurp(ready));
    const int W = geometry["view_width"], H = geometry["view_height"];
    const std::string window = firstLine("xdotool search --sync --name '^thinvol$'");
    ASSERT_FALSE(window.empty());
    ASSERT_TRUE(xdo("mousemove --window " + window + " " + std::to_string(W / 4) + " " +
                    std::to_string(H / 2)));
    std::this_thread::sleep_for(100ms);
    ASSERT_TRUE(xdo("mousedown 1"));
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(moment(rng)));
    for (int step = 0; std::chrono::steady_clock::now() < until; ++step) {
      const int x = W / 4 + (step * 7) % (W / 2);
      (void)xdo("mousemove --window " + window + " " + std::to_string(x) + " " +
                std::to_string(H / 2) + " key s");
      std::this_thread::sleep_for(60ms);
    }
    // The last S, and the kill at a random moment of the next few frames:
    // where the save runs.
    (void)xdo("key s");
    std::this_thread::sleep_for(std::chrono::duration<double>(after(rng)));
    ::kill(app.pid, SIGKILL);
    int status = 0;
    ::waitpid(app.pid, &status, 0);
    (void)xdo("mouseup 1");
    ASSERT_TRUE(monotone.check(session));
  }
  std::printf("[ kill ] %d rounds: every session loaded, none stepped back; %d grew since the "
              "previous round, %d kills left a save in progress\n",
              rounds, monotone.grown, monotone.insideSave);
  EXPECT_GT(monotone.grown, 0) << "no round's painting was saved";
}

}  // namespace
}  // namespace thinvol::test
