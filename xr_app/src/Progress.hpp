// Progress of long work on the terminal (spec §1): a bar with ETA when stderr
// is a TTY, else a one-line update every few seconds. Silent for work that
// finishes within a second, and with --quiet.
#pragma once

#include <chrono>
#include <string>

namespace thinvol::app {

class Progress {
 public:
  Progress(std::string label, bool quiet);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void update(double fraction);  // 0..1
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  bool quiet_, tty_, drawn_ = false, finished_ = false;
  Clock::time_point start_, lastDraw_;
};

}  // namespace thinvol::app
