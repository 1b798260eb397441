#include "Progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace thinvol::app {

Progress::Progress(std::string label, bool quiet)
    : label_(std::move(label)),
      quiet_(quiet),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(Clock::now()),
      lastDraw_(start_) {}

Progress::~Progress() {
  finish();
}

void Progress::update(double fraction) {
  if (quiet_ || finished_) return;
  auto now = Clock::now();
  double elapsed = std::chrono::duration<double>(now - start_).count();
  double sinceDraw = std::chrono::duration<double>(now - lastDraw_).count();
  // Quick work stays silent; a TTY redraws at 10 Hz, a log gets a line per 5 s.
  if (elapsed < 1.0 || sinceDraw < (tty_ ? 0.1 : 5.0)) return;
  lastDraw_ = now;
  fraction = std::clamp(fraction, 0.0, 1.0);
  double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  if (tty_) {
    const int width = 30;
    int filled = int(fraction * width);
    std::string bar(std::size_t(filled), '#');
    bar.append(std::size_t(width - filled), ' ');
    std::fprintf(stderr, "\r%s [%s] %3.0f%% ETA %.0f s ", label_.c_str(), bar.c_str(),
                 100.0 * fraction, eta);
  } else {
    std::fprintf(stderr, "%s: %.0f%% (ETA %.0f s)\n", label_.c_str(), 100.0 * fraction, eta);
  }
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (drawn_ && tty_) std::fprintf(stderr, "\n");
}

}  // namespace thinvol::app
