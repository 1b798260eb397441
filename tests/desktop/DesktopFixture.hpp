// The desktop tests' harness: one Xvfb per test binary (started here, on a
// display number it picks itself), child processes that never block a test
// forever, and xdotool. THINVOL_VALIDATION=1 for every child.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "CliTestUtil.hpp"

namespace thinvol::test {

using namespace std::chrono_literals;

inline bool onPath(const char* tool) {
  std::string cmd = std::string("command -v ") + tool + " >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

// One Xvfb for the whole suite, on a display number it picks itself.
class Xvfb {
 public:
  bool start() {
    int fds[2];
    if (pipe(fds) != 0) return false;
    pid_ = fork();
    if (pid_ == 0) {
      close(fds[0]);
      std::string fd = std::to_string(fds[1]);
      int devnull = open("/dev/null", O_WRONLY);
      dup2(devnull, 1);
      dup2(devnull, 2);
      execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1280x800x24", "-nolisten",
             "tcp", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    std::string number;
    char c;
    while (read(fds[0], &c, 1) == 1 && c != '\n') number += c;
    close(fds[0]);
    if (number.empty()) return false;
    display_ = ":" + number;
    return true;
  }
  void stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }
  const std::string& display() const { return display_; }

 private:
  pid_t pid_ = -1;
  std::string display_;
};

inline Xvfb gXvfb;

// A child process with stdout/stderr to files; the test never blocks forever.
struct Child {
  pid_t pid = -1;
  int wait(std::chrono::seconds limit) {
    auto until = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (std::chrono::steady_clock::now() < until) {
      if (waitpid(pid, &status, WNOHANG) == pid)
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      std::this_thread::sleep_for(20ms);
    }
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    return -2;  // timed out
  }
};

inline Child spawn(const std::vector<std::string>& args, const fs::path& out, const fs::path& err,
                   const fs::path& cwd = {}) {
  Child c;
  c.pid = fork();
  if (c.pid == 0) {
    if (!cwd.empty() && chdir(cwd.c_str()) != 0) _exit(126);
    int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int in = open("/dev/null", O_RDONLY);
    dup2(o, 1);
    dup2(e, 2);
    dup2(in, 0);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return c;
}

class DesktopTest : public CliFixture {
 protected:
  static void SetUpTestSuite() {
    if (!onPath("Xvfb")) return;
    if (gXvfb.start()) setenv("DISPLAY", gXvfb.display().c_str(), 1);
    setenv("THINVOL_VALIDATION", "1", 1);
  }
  static void TearDownTestSuite() { gXvfb.stop(); }
  void SetUp() override {
    CliFixture::SetUp();
    if (gXvfb.display().empty()) GTEST_SKIP() << "Xvfb is not installed or did not start";
  }
  // No validation message (the instance's messenger prints "vulkan ...").
  static void expectNoValidation(const std::string& err) {
    EXPECT_EQ(err.find("vulkan "), std::string::npos) << err;
  }
  nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }
  bool xdo(const std::string& args) {
    std::string cmd = "xdotool " + args + " >/dev/null 2>&1";
    return std::system(cmd.c_str()) == 0;
  }
};

}  // namespace thinvol::test
