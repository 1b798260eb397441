#include "scene/ReaderCrash.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>

namespace thinvol {
namespace {

// Per thread: the handler runs on the thread that faulted, and reads on
// other threads neither hide nor name its file. Fixed buffers, so the
// handler touches no heap (thread_local of the executable: no allocation on
// access either).
constexpr std::size_t kMaxName = 4096;
thread_local char gFile[kMaxName + 1] = {};
thread_local std::atomic<int> gDepth{0};
std::atomic<int> gUserFd{-1};
char gAltStack[1 << 16];

void writeAll(int fd, const char* s) {
  std::size_t n = std::strlen(s);
  while (n > 0) {
    const ssize_t w = ::write(fd, s, n);
    if (w <= 0) return;
    s += w;
    n -= std::size_t(w);
  }
}

void onFatalSignal(int sig) {
  if (gDepth.load() <= 0) {
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    return;
  }
  const int fd = gUserFd.load() >= 0 ? gUserFd.load() : 2;
  writeAll(fd, "error: ");
  writeAll(fd, gFile);
  writeAll(fd, ": the reader crashed on this file (");
  writeAll(fd, fatalSignalText(sig));
  writeAll(fd, "): it is damaged or not what its name says\n");
  ::_exit(2);
}

}  // namespace

// The sanitizers handle these signals themselves, with the report a fault
// in their builds is for.
#if defined(__SANITIZE_ADDRESS__)
#define THINVOL_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define THINVOL_SANITIZED 1
#endif
#endif

const char* fatalSignalText(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV, an invalid memory access";
    case SIGBUS: return "SIGBUS, a bus error";
    case SIGFPE: return "SIGFPE, an arithmetic fault";
    case SIGILL: return "SIGILL, an illegal instruction";
    case SIGABRT: return "SIGABRT, an abort or a failed assertion";
    case SIGKILL: return "SIGKILL";
    default: return "a fatal signal";
  }
}

bool sanitizedBuild() {
#ifdef THINVOL_SANITIZED
  return true;
#else
  return false;
#endif
}

bool readerCrashHandlerAvailable() { return !sanitizedBuild(); }

void installReaderCrashHandler() {
  if (!readerCrashHandlerAvailable()) return;
  stack_t ss{};
  ss.ss_sp = gAltStack;
  ss.ss_size = sizeof gAltStack;
  ::sigaltstack(&ss, nullptr);
  struct sigaction sa {};
  sa.sa_handler = onFatalSignal;
  sa.sa_flags = SA_ONSTACK | SA_NODEFER;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::sigaction(sig, &sa, nullptr);
}

ReadingFile::ReadingFile(std::string_view file) : depthBefore_(gDepth.load()) {
  if (depthBefore_ > 0) previous_ = gFile;
  mark(file, depthBefore_ + 1);
}

ReadingFile::~ReadingFile() {
  if (depthBefore_ > 0)
    mark(previous_, depthBefore_);
  else
    gDepth.store(0);
}

void ReadingFile::mark(std::string_view file, int depth) {
  // The handler ignores the name while it is rewritten.
  gDepth.store(0);
  const std::size_t n = std::min(file.size(), kMaxName);
  std::memcpy(gFile, file.data(), n);
  gFile[n] = '\0';
  gDepth.store(depth);
}

void setUserStderr(int fd) { gUserFd.store(fd); }

}  // namespace thinvol
