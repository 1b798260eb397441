#include "LibraryOutput.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "scene/ReaderCrash.hpp"

namespace thinvol::detail {

LibraryOutput::LibraryOutput() {
  oldErr_ = std::cerr.rdbuf(text_.rdbuf());
  oldOut_ = std::cout.rdbuf(text_.rdbuf());
  std::fflush(stderr);
  char name[] = "/tmp/thinvol-stderr-XXXXXX";
  tmpFd_ = ::mkstemp(name);
  if (tmpFd_ >= 0) {
    ::unlink(name);
    savedFd_ = ::dup(2);
    if (savedFd_ < 0 || ::dup2(tmpFd_, 2) < 0) {
      if (savedFd_ >= 0) ::close(savedFd_);
      savedFd_ = -1;
    }
  }
  // A crash inside the library still reaches the user (ReaderCrash.hpp).
  if (savedFd_ >= 0) setUserStderr(savedFd_);
  active_ = true;
}

LibraryOutput::~LibraryOutput() {
  restore();
  if (tmpFd_ >= 0) ::close(tmpFd_);
}

void LibraryOutput::restore() {
  if (!active_) return;
  active_ = false;
  std::cerr.rdbuf(oldErr_);
  std::cout.rdbuf(oldOut_);
  std::fflush(stderr);
  if (savedFd_ >= 0) {
    setUserStderr(-1);
    ::dup2(savedFd_, 2);
    ::close(savedFd_);
    savedFd_ = -1;
    // What went to descriptor 2: at most 64 KiB of it.
    std::string c(std::size_t(1) << 16, '\0');
    const ssize_t n = ::pread(tmpFd_, c.data(), c.size(), 0);
    c.resize(n > 0 ? std::size_t(n) : 0);
    taken_ += c;
  }
  taken_ = text_.str() + taken_;
}

std::string LibraryOutput::take() {
  restore();
  return taken_;
}

std::string LibraryOutput::firstLine() {
  const std::string all = take();
  std::size_t pos = 0;
  while (pos < all.size()) {
    std::size_t nl = all.find('\n', pos);
    if (nl == std::string::npos) nl = all.size();
    std::string line = all.substr(pos, nl - pos);
    const std::size_t a = line.find_first_not_of(" \t\r*");
    if (a != std::string::npos) {
      const std::size_t b = line.find_last_not_of(" \t\r");
      return line.substr(a, b - a + 1);
    }
    pos = nl + 1;
  }
  return {};
}

}  // namespace thinvol::detail
