// Running the thinvol binary from a test, as a user runs it: a scratch folder
// per test, the exit code and what went to stdout and stderr.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace thinvol::test {

namespace fs = std::filesystem;

struct RunResult {
  int code = -1;
  std::string out, err;
};

inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Exactly one line on stderr, "error: ...", mentioning `where` and `phrase`.
inline void expectOneErrorLine(const RunResult& r, const std::string& where,
                               const std::string& phrase) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(phrase), std::string::npos) << r.err;
}

// A fixture with a fresh scratch folder (kept when the test fails).
class CliFixture : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::temp_directory_path() / (std::string("thinvol-cli-") + info->test_suite_name() + "-" +
                                       info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir);
  }
  RunResult run(const std::vector<std::string>& args) { return runWith({}, args); }
  // The binary started by `prefix` (e.g. /usr/bin/time -f %M -o FILE).
  RunResult runWith(const std::vector<std::string>& prefix, const std::vector<std::string>& args) {
    std::string cmd;
    for (const auto& p : prefix) cmd += shellQuote(p) + " ";
    cmd += shellQuote(THINVOL_BINARY);
    for (const auto& a : args) cmd += " " + shellQuote(a);
    cmd += " >" + shellQuote((dir / "stdout.txt").string()) + " 2>" +
           shellQuote((dir / "stderr.txt").string());
    int status = std::system(cmd.c_str());
    RunResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir / "stdout.txt");
    r.err = slurp(dir / "stderr.txt");
    return r;
  }
  fs::path write(const std::string& name, const std::string& content) {
    fs::path p = dir / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
};

}  // namespace thinvol::test
