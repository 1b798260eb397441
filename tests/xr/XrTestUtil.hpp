// Running `thinvol xr` on the real Monado runtime (from .deps/, null
// compositor) with the Vulkan validation layer and the OpenXR core
// validation layer on; reading its --capture output back.
#pragma once

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

namespace thinvol::test {

namespace fs = std::filesystem;
using json = nlohmann::json;

inline std::string slurpFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The Monado manifest: $XR_RUNTIME_JSON, else the one scripts/setup.sh builds.
inline std::string monadoManifest() {
  if (const char* e = std::getenv("XR_RUNTIME_JSON"); e && *e) return e;
  return THINVOL_MONADO_MANIFEST;
}

// Skips the test (with the reason) only when the runtime is not built.
#define SKIP_WITHOUT_MONADO()                                                          \
  do {                                                                                 \
    if (!std::filesystem::exists(::thinvol::test::monadoManifest()))                   \
      GTEST_SKIP() << "Monado manifest missing: " << ::thinvol::test::monadoManifest() \
                   << " (scripts/setup.sh builds it)";                                 \
  } while (false)

enum class Driver { Simulated, Remote };

// Monado's remote driver on a port of this run's own (its config's
// "remote" node: config_v0.json under $XDG_CONFIG_HOME/monado), so two
// checkouts, or two runs, never meet on the default 4242. The port is one
// the kernel just handed out on the loopback.
struct RemotePort {
  std::uint16_t port = 0;
  std::string env;  // XDG_CONFIG_HOME=..., for the command's environment
};
inline RemotePort remoteDriverPort(const fs::path& configHome) {
  RemotePort r;
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  if (fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
    r.port = ntohs(addr.sin_port);
  if (fd >= 0) ::close(fd);
  fs::create_directories(configHome / "monado");
  std::ofstream(configHome / "monado" / "config_v0.json")
      << "{\"remote\": {\"version\": 0, \"port\": " << r.port << ", \"view_count\": 2}}\n";
  r.env = "XDG_CONFIG_HOME=" + quote(configHome.string());
  return r;
}

// The environment of one run: null compositor, the chosen driver, both
// validation layers.
inline std::string xrEnvironment(Driver d) {
  std::string env = "env -u P_OVERRIDE_ACTIVE_CONFIG -u SIMULATED_ENABLE XR_RUNTIME_JSON=" +
                    quote(monadoManifest()) +
                    " XRT_COMPOSITOR_NULL=1 XRT_LOG=warn THINVOL_VALIDATION=1"
                    " XR_ENABLE_API_LAYERS=XR_APILAYER_LUNARG_core_validation";
  env += d == Driver::Simulated ? " SIMULATED_ENABLE=1" : " P_OVERRIDE_ACTIVE_CONFIG=remote";
  return env;
}

// A fresh folder per test, `dir`, removed after a passing test (kept with
// the app's logs when it fails).
class XrTestDir : public ::testing::Test {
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

// Runs `sh -c command` in a child process (command starts with `exec`, so
// the pid is the app's); -1 when fork fails.
inline pid_t spawnShell(const std::string& command) {
  pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

inline std::string commandLine(const std::vector<std::string>& args) {
  std::string cmd = quote(THINVOL_BINARY);
  for (const auto& a : args) cmd += " " + quote(a);
  return cmd;
}

struct XrRun {
  int code = -1;
  std::string out, err;
};

// Zero validation messages: the app's own summary line (both layers'
// counts) and no message text from either layer anywhere.
inline void expectNoValidationMessages(const XrRun& r) {
  EXPECT_NE(r.err.find("validation: vulkan 0 warnings, 0 errors; openxr 0 messages"),
            std::string::npos)
      << r.err;
  for (const char* bad :
       {"VUID-", "Validation Error", "Validation Warning", "openxr error", "openxr warning"}) {
    EXPECT_EQ(r.out.find(bad), std::string::npos) << bad << " in stdout:\n" << r.out;
    EXPECT_EQ(r.err.find(bad), std::string::npos) << bad << " in stderr:\n" << r.err;
  }
}

inline json readJson(const fs::path& p) {
  std::ifstream f(p);
  return json::parse(f);
}

inline glm::dvec3 vec3Of(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

inline glm::dmat4 matrixOf(const json& columnMajor) {
  glm::dmat4 m(1.0);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m[c][r] = columnMajor.at(c * 4 + r).get<double>();
  return m;
}

struct PoseJ {
  glm::dvec3 position;
  glm::dquat orientation;
};
inline PoseJ poseOf(const json& j) {
  const json& q = j.at("orientation_xyzw");
  return {vec3Of(j.at("position")), glm::dquat(q.at(3).get<double>(), q.at(0).get<double>(),
                                               q.at(1).get<double>(), q.at(2).get<double>())};
}

}  // namespace thinvol::test
