// Autosave (spec §4): saves a session at most once per interval (10 s) while
// it is dirty, and on flush() and destruction (exit). The save runs on a
// worker thread, so an edit never waits for the disk.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "scene/Result.hpp"

namespace thinvol::interaction {

class SessionAutosave {
 public:
  // Called on the worker thread; it must be safe to call while the owner
  // keeps editing (e.g. it copies the state under the owner's lock, or the
  // owner only edits between markDirty() and the next frame's snapshot).
  using SaveFn = std::function<Result<void>()>;

  explicit SessionAutosave(SaveFn save,
                           std::chrono::milliseconds interval = std::chrono::seconds(10));
  // Saves once more if dirty (the "on exit" save), then stops the worker.
  ~SessionAutosave();
  SessionAutosave(const SessionAutosave&) = delete;
  SessionAutosave& operator=(const SessionAutosave&) = delete;

  // An edit happened: a save follows within the interval.
  void markDirty();
  // Saves now if dirty and waits for it; returns that save's result (or the
  // latest one when nothing was dirty).
  Result<void> flush();

  std::uint64_t saveCount() const;         // saves attempted so far
  std::optional<Error> lastError() const;  // of the latest failed save, cleared by a success

 private:
  void run();
  Result<void> saveOnce();

  SaveFn save_;
  std::chrono::milliseconds interval_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool dirty_ = false, stop_ = false;
  std::uint64_t flushRequested_ = 0, flushServed_ = 0;
  std::chrono::steady_clock::time_point lastSave_;
  std::uint64_t saves_ = 0;
  Result<void> lastResult_;
  std::optional<Error> lastError_;
  std::thread worker_;  // last: started after every member above exists
};

}  // namespace thinvol::interaction
