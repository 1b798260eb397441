#include "ChildRead.hpp"

#include "scene/ReaderCrash.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <new>
#include <sstream>
#include <thread>

namespace thinvol::detail {
namespace {

// What the child writes at the start of the memfd; the voxels and then the
// error text follow it.
struct Reply {
  std::uint32_t magic = 0x74767264;  // "tvrd"
  std::uint32_t ok = 0;
  std::int32_t code = 0;
  std::int32_t dims[3] = {0, 0, 0};
  std::uint32_t type = 0;
  double spacing[3] = {1, 1, 1};
  double origin[3] = {0, 0, 0};
  double direction[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::uint64_t voxelBytes = 0;
  std::uint64_t whatBytes = 0;
};

bool writeAll(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w <= 0) return false;
    p += w;
    n -= std::size_t(w);
  }
  return true;
}

bool readAt(int fd, void* data, std::size_t n, std::uint64_t offset) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::pread(fd, p, n, off_t(offset));
    if (r <= 0) return false;
    p += r;
    n -= std::size_t(r);
    offset += std::uint64_t(r);
  }
  return true;
}

std::uint64_t mappedBytes() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t pages = 0;
  statm >> pages;
  return pages * std::uint64_t(::sysconf(_SC_PAGESIZE));
}

[[noreturn]] void runChild(int fd, std::uint64_t memoryBytes,
                           const std::function<Result<Volume>()>& read) {
  // The parent reports what happens here; the child prints nothing and
  // dies of its signals as they come.
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0) {
    ::dup2(null, 1);
    ::dup2(null, 2);
  }
  static std::ostringstream sink;
  std::cerr.rdbuf(sink.rdbuf());
  std::cout.rdbuf(sink.rdbuf());
  std::clog.rdbuf(sink.rdbuf());
  if (!sanitizedBuild()) {  // no address-space limit under ASan
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max = mappedBytes() + memoryBytes + (std::uint64_t(1) << 30);
    ::setrlimit(RLIMIT_AS, &limit);
  }
  Reply reply;
  std::string what;
  Volume volume;
  try {
    Result<Volume> r = read();
    if (r.ok()) {
      volume = std::move(*r);
      reply.ok = 1;
    } else {
      reply.code = std::int32_t(r.error().code);
      what = r.error().what;
    }
  } catch (const std::bad_alloc&) {
    reply.code = std::int32_t(ErrorCode::BadInput);
    what = "the reader ran out of its memory bound (the header claims more than the file holds)";
  } catch (const std::exception& e) {
    reply.code = std::int32_t(ErrorCode::BadInput);
    what = std::string("the reader failed: ") + e.what();
  }
  if (reply.ok) {
    const glm::ivec3 d = volume.dims();
    reply.dims[0] = d.x, reply.dims[1] = d.y, reply.dims[2] = d.z;
    reply.type = std::uint32_t(volume.type());
    for (int i = 0; i < 3; ++i) {
      reply.spacing[i] = volume.spacing()[i];
      reply.origin[i] = volume.origin()[i];
      for (int j = 0; j < 3; ++j) reply.direction[i * 3 + j] = volume.direction()[i][j];
    }
    reply.voxelBytes = volume.byteSize();
  }
  reply.whatBytes = what.size();
  const bool sent = writeAll(fd, &reply, sizeof reply) &&
                    (!reply.ok || writeAll(fd, volume.bytes().data(), volume.byteSize())) &&
                    writeAll(fd, what.data(), what.size());
  ::_exit(sent ? 0 : 3);
}

}  // namespace

double childReadSeconds(std::uint64_t inputBytes) {
  return 10.0 + double(inputBytes) / double(std::uint64_t(32) << 20);
}

Result<Volume> readInChild(const std::string& where, const char* library,
                           std::uint64_t memoryBytes, double seconds,
                           const std::function<Result<Volume>()>& read) {
  const std::string reader = std::string("the ") + library + " reader";
  const int fd = ::memfd_create("thinvol-child-read", MFD_CLOEXEC);
  if (fd < 0) return Error{ErrorCode::Internal, where, "cannot create a memfd for " + reader};
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    return Error{ErrorCode::Internal, where, std::string("cannot fork ") + reader};
  }
  if (pid == 0) runChild(fd, memoryBytes, read);

  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  bool killed = false;
  for (auto pause = std::chrono::microseconds(200);;
       pause = std::min(pause * 2, std::chrono::microseconds(20000))) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) break;
    if (!killed && std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      killed = true;
    }
    std::this_thread::sleep_for(pause);
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (killed)
    return badInput(where, reader + " did not finish within " + std::to_string(int(seconds)) +
                               " s (a damaged or hostile file)");
  if (WIFSIGNALED(status))
    return badInput(where, reader + " crashed on this file (" + fatalSignalText(WTERMSIG(status)) +
                               "): it is damaged or not what its name says");
  Reply reply;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !readAt(fd, &reply, sizeof reply, 0) ||
      reply.magic != Reply{}.magic)
    return Error{ErrorCode::Internal, where, reader + " ended without an answer"};
  const std::uint64_t whatAt = sizeof reply + (reply.ok ? reply.voxelBytes : 0);
  if (!reply.ok) {
    std::string what(std::min<std::uint64_t>(reply.whatBytes, 4096), '\0');
    if (!readAt(fd, what.data(), what.size(), whatAt))
      return Error{ErrorCode::Internal, where, reader + " ended without an answer"};
    return Error{ErrorCode(reply.code), where, what};
  }
  Volume volume(glm::ivec3(reply.dims[0], reply.dims[1], reply.dims[2]), VoxelType(reply.type));
  if (volume.byteSize() != reply.voxelBytes ||
      !readAt(fd, volume.bytes().data(), volume.byteSize(), sizeof reply))
    return Error{ErrorCode::Internal, where, reader + " sent a short answer"};
  glm::dmat3 direction(1.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) direction[i][j] = reply.direction[i * 3 + j];
  volume.setSpacing(glm::dvec3(reply.spacing[0], reply.spacing[1], reply.spacing[2]));
  volume.setOrigin(glm::dvec3(reply.origin[0], reply.origin[1], reply.origin[2]));
  volume.setDirection(direction);
  volume.updateStatistics();
  return volume;
}

}  // namespace thinvol::detail
