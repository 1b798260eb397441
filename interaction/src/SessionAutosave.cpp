#include "interaction/SessionAutosave.hpp"

#include <exception>

namespace thinvol::interaction {

SessionAutosave::SessionAutosave(SaveFn save, std::chrono::milliseconds interval)
    : save_(std::move(save)),
      interval_(interval),
      // The first save may follow the first edit at once; later ones wait.
      lastSave_(std::chrono::steady_clock::now() - interval),
      worker_([this] { run(); }) {}

SessionAutosave::~SessionAutosave() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void SessionAutosave::markDirty() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (dirty_) return;  // already pending: no wake-up needed
    dirty_ = true;
  }
  cv_.notify_all();
}

Result<void> SessionAutosave::flush() {
  std::unique_lock<std::mutex> lock(mutex_);
  std::uint64_t ticket = ++flushRequested_;
  cv_.notify_all();
  cv_.wait(lock, [&] { return flushServed_ >= ticket; });
  return lastResult_;
}

std::uint64_t SessionAutosave::saveCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return saves_;
}

std::optional<Error> SessionAutosave::lastError() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return lastError_;
}

Result<void> SessionAutosave::saveOnce() {
  // The worker must survive anything the callable throws: report it instead.
  try {
    return save_();
  } catch (const std::exception& e) {
    return Error{ErrorCode::Internal, "autosave", e.what()};
  } catch (...) {
    return Error{ErrorCode::Internal, "autosave", "unknown exception"};
  }
}

void SessionAutosave::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    const bool flushWanted = flushRequested_ > flushServed_;
    if (dirty_ && (flushWanted || stop_ || now >= lastSave_ + interval_)) {
      // Edits made while the save runs set dirty_ again and get the next one.
      dirty_ = false;
      const std::uint64_t serves = flushRequested_;
      lock.unlock();
      Result<void> r = saveOnce();
      lock.lock();
      lastSave_ = std::chrono::steady_clock::now();
      ++saves_;
      lastResult_ = r;
      if (r.ok()) {
        lastError_.reset();
      } else {
        lastError_ = r.error();
        if (!stop_) dirty_ = true;  // retried after the interval; not at exit
      }
      flushServed_ = std::max(flushServed_, serves);
      cv_.notify_all();
      continue;
    }
    if (flushWanted && !dirty_) {
      flushServed_ = flushRequested_;
      cv_.notify_all();
      continue;
    }
    if (stop_) return;
    if (dirty_)
      cv_.wait_until(lock, lastSave_ + interval_);
    else
      cv_.wait(lock);
  }
}

}  // namespace thinvol::interaction
