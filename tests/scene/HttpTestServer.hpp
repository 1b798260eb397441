// The local test HTTP server (http_test_server.py, beside this file) as a
// RAII object: start() spawns /usr/bin/python3 with the script on a folder
// and flags, reads the port it prints and returns its root URL; stop() (and
// the destructor) kill it. Every request it answered is in requestLog(), one
// JSON object each (method, path, range, concurrent, peer, time). It listens
// on 127.0.0.1 only and exits on its own when the test process dies (its
// stdin closes) or after two minutes.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

extern char** environ;

namespace thinvol::test {

// A proxy from the environment must not see loopback requests; call before
// any request (curl reads these per transfer).
inline void bypassProxyForLoopback() {
  ::setenv("no_proxy", "127.0.0.1,localhost", 1);
  ::setenv("NO_PROXY", "127.0.0.1,localhost", 1);
}

// "http://127.0.0.1:PORT" with a port that was free a moment ago: nothing
// listens there. Empty when no socket could be bound.
inline std::string closedPortUrl() {
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return {};
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
            ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0;
  ::close(fd);
  return ok ? "http://127.0.0.1:" + std::to_string(ntohs(addr.sin_port)) : std::string();
}

class HttpTestServer {
 public:
  HttpTestServer() {
    static std::atomic<int> counter{0};
    dir_ = std::filesystem::temp_directory_path() /
           ("thinvol-http-server-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  }
  ~HttpTestServer() {
    stop();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  HttpTestServer(const HttpTestServer&) = delete;
  HttpTestServer& operator=(const HttpTestServer&) = delete;

  // Serves folder with these flags (a running server is stopped first, the
  // log starts empty). Returns the root URL ("http://127.0.0.1:PORT"), or ""
  // with the reason in error().
  std::string start(const std::filesystem::path& folder,
                    const std::vector<std::string>& flags = {}) {
    stop();
    url_.clear();
    error_.clear();
    const std::filesystem::path script = scriptPath();
    if (!std::filesystem::exists(kPython)) return fail(std::string(kPython) + " is missing");
    if (!std::filesystem::exists(script)) return fail(script.string() + " is missing");
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    std::filesystem::remove(logPath(), ec);
    std::vector<std::string> args = {kPython,   script.string(), folder.string(), "--log",
                                     logPath(), "--watch-stdin", "--lifetime",    "120"};
    args.insert(args.end(), flags.begin(), flags.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);

    int out[2], in[2];
    if (::pipe2(out, O_CLOEXEC) != 0) return fail(std::string("pipe: ") + std::strerror(errno));
    if (::pipe2(in, O_CLOEXEC) != 0) {
      ::close(out[0]);
      ::close(out[1]);
      return fail(std::string("pipe: ") + std::strerror(errno));
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, in[0], 0);
    posix_spawn_file_actions_adddup2(&actions, out[1], 1);
    const std::string errPath = (dir_ / "server.err").string();
    posix_spawn_file_actions_addopen(&actions, 2, errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    int rc = ::posix_spawn(&pid_, kPython, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(in[0]);
    ::close(out[1]);
    stdin_ = in[1];
    stdout_ = out[0];
    if (rc != 0) {
      pid_ = -1;
      stop();
      return fail(std::string("posix_spawn: ") + std::strerror(rc));
    }

    // The first line of its stdout is the port.
    std::string line;
    const auto t0 = std::chrono::steady_clock::now();
    while (line.find('\n') == std::string::npos &&
           std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10)) {
      pollfd p{stdout_, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buf[64];
      ssize_t n = ::read(stdout_, buf, sizeof buf);
      if (n <= 0) break;
      line.append(buf, std::size_t(n));
    }
    const int port = std::atoi(line.c_str());
    if (port <= 0) {
      stop();
      return fail("the test server printed no port; its stderr: " + readText(errPath));
    }
    url_ = "http://127.0.0.1:" + std::to_string(port);
    return url_;
  }

  void stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
    }
    for (int* fd : {&stdin_, &stdout_})
      if (*fd >= 0) {
        ::close(*fd);
        *fd = -1;
      }
  }

  const std::string& url() const { return url_; }
  const std::string& error() const { return error_; }

  // The requests answered so far (also after stop(), until the next start()).
  std::vector<nlohmann::json> requestLog() const {
    std::vector<nlohmann::json> entries;
    std::ifstream in(logPath());
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) entries.push_back(nlohmann::json::parse(line));
    return entries;
  }

  // Requests whose path (as sent, with its query) is exactly this.
  std::size_t requestsFor(const std::string& path) const {
    std::size_t n = 0;
    for (const auto& e : requestLog()) n += e["path"] == path;
    return n;
  }

 private:
  static constexpr const char* kPython = "/usr/bin/python3";

  // Beside this file; __FILE__ is absolute in CMake builds, the data folder
  // (tests/data) is the fallback.
  static std::filesystem::path scriptPath() {
    std::filesystem::path p = std::filesystem::path(__FILE__).parent_path() / "http_test_server.py";
#ifdef THINVOL_TEST_DATA_DIR
    if (!std::filesystem::exists(p))
      p = std::filesystem::path(THINVOL_TEST_DATA_DIR).parent_path() / "scene" / p.filename();
#endif
    return p;
  }

  static std::string readText(const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }

  std::string logPath() const {
    return (dir_ / "requests.log").string();
  }

  std::string fail(std::string why) {
    error_ = std::move(why);
    return {};
  }

  std::filesystem::path dir_;  // the log and the server's stderr
  pid_t pid_ = -1;
  int stdin_ = -1, stdout_ = -1;
  std::string url_, error_;
};

}  // namespace thinvol::test
