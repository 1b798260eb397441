// The autosave of spec §4: at most one save per interval while edits happen,
// a save on flush() and on destruction, off the caller's thread. Asserts are
// on counts and on what the last save saw, never on how long anything took.
#include <atomic>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "interaction/SessionAutosave.hpp"

namespace thinvol::test {

namespace {

using interaction::SessionAutosave;
using namespace std::chrono_literals;

// A stand-in for the session: a version the editor bumps, and what the
// saves saw.
struct FakeSession {
  std::atomic<int> version{0};
  std::atomic<int> savedVersion{-1};
  std::atomic<int> saves{0};
  std::atomic<bool> fail{false};
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<bool> savedOnCallerThread{false};
  SessionAutosave::SaveFn saver() {
    return [this]() -> Result<void> {
      if (std::this_thread::get_id() == caller) savedOnCallerThread = true;
      ++saves;
      if (fail) return ioError("session", "disk full");
      savedVersion = version.load();
      return {};
    };
  }
};

bool waitFor(const std::function<bool()>& done) {
  auto until = std::chrono::steady_clock::now() + 10s;
  while (!done())
    if (std::chrono::steady_clock::now() > until)
      return false;
    else
      std::this_thread::sleep_for(1ms);
  return true;
}

TEST(SessionAutosave, RapidEditsWithinOneIntervalSaveAtMostTwice) {
  FakeSession s;
  {
    SessionAutosave autosave(s.saver(), 400ms);
    for (int i = 0; i < 1000; ++i) {
      ++s.version;
      autosave.markDirty();
    }
    // The first edit may save at once; the rest wait for the interval.
    ASSERT_TRUE(waitFor([&] { return s.saves >= 1; }));
    EXPECT_LE(s.saves, 2);
  }
  // Destruction saved whatever was still dirty: the last version is on disk.
  EXPECT_LE(s.saves, 2);
  EXPECT_EQ(s.savedVersion, 1000);
  EXPECT_FALSE(s.savedOnCallerThread);
}

TEST(SessionAutosave, SavesAgainAfterTheIntervalWhileEditsGoOn) {
  FakeSession s;
  SessionAutosave autosave(s.saver(), 20ms);
  ++s.version;
  autosave.markDirty();
  ASSERT_TRUE(waitFor([&] { return s.savedVersion == 1; }));
  ++s.version;
  autosave.markDirty();
  // No flush: the periodic save alone picks up the second edit.
  ASSERT_TRUE(waitFor([&] { return s.savedVersion == 2; }));
  EXPECT_EQ(autosave.saveCount(), std::uint64_t(s.saves.load()));
}

TEST(SessionAutosave, FlushSavesWhenDirtyAndOnlyThen) {
  FakeSession s;
  SessionAutosave autosave(s.saver(), std::chrono::hours(1));
  EXPECT_TRUE(autosave.flush().ok());
  EXPECT_EQ(s.saves, 0);  // nothing to save
  for (int i = 0; i < 50; ++i) {
    ++s.version;
    autosave.markDirty();
  }
  EXPECT_LE(s.saves, 1);  // at most the immediate first save
  ASSERT_TRUE(autosave.flush().ok());
  EXPECT_EQ(s.savedVersion, 50);
  int after = s.saves;
  EXPECT_LE(after, 2);
  EXPECT_TRUE(autosave.flush().ok());
  EXPECT_EQ(s.saves, after);  // clean: no further save
}

TEST(SessionAutosave, FailedSavesAreReportedAndRetried) {
  FakeSession s;
  SessionAutosave autosave(s.saver(), std::chrono::hours(1));
  s.fail = true;
  ++s.version;
  autosave.markDirty();
  Result<void> r = autosave.flush();
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("disk full"), std::string::npos);
  ASSERT_TRUE(autosave.lastError().has_value());
  // Still dirty: the next flush tries again and succeeds.
  s.fail = false;
  EXPECT_TRUE(autosave.flush().ok());
  EXPECT_EQ(s.savedVersion, 1);
  EXPECT_FALSE(autosave.lastError().has_value());
}

TEST(SessionAutosave, ExceptionsInTheSaveBecomeErrors) {
  SessionAutosave autosave([]() -> Result<void> { throw std::runtime_error("boom"); },
                           std::chrono::hours(1));
  autosave.markDirty();
  Result<void> r = autosave.flush();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::Internal);
  EXPECT_NE(r.error().message().find("boom"), std::string::npos);
}

}  // namespace

}  // namespace thinvol::test
