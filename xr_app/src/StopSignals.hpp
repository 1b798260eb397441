// SIGINT / SIGTERM end an interactive loop (the desktop window, the XR
// session) cleanly, so that it saves the session on the way out: while a
// StopSignals lives, the signals set stopRequested() instead of killing the
// process; the previous handlers come back when it goes.
#pragma once

#include <atomic>
#include <csignal>

namespace thinvol::app {

// The flag the handlers set (process-wide; lock-free, so signal-safe).
std::atomic<bool>& stopRequested();

class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction oldInt_ {
  }, oldTerm_{};
};

}  // namespace thinvol::app
