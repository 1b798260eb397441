// A fatal signal inside a reader: one error line naming the file and exit
// code 2, also while the reader's output is being captured (descriptor 2
// pointed elsewhere); outside a read the signal still kills the process.
// Real signals in a forked child (gtest death tests), the real handler.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <thread>

#include "../../scene/src/LibraryOutput.hpp"
#include "scene/ReaderCrash.hpp"

namespace thinvol {
namespace {

class ReaderCrashDeathTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!readerCrashHandlerAvailable()) GTEST_SKIP() << "the sanitizers own these signals";
    GTEST_FLAG_SET(death_test_style, "threadsafe");
  }
};

TEST_F(ReaderCrashDeathTest, ACrashWhileReadingIsOneErrorLine) {
  EXPECT_EXIT(
      {
        installReaderCrashHandler();
        ReadingFile reading("scans/bad.nrrd");
        std::raise(SIGSEGV);
      },
      ::testing::ExitedWithCode(2),
      "^error: scans/bad\\.nrrd: the reader crashed on this file \\(SIGSEGV, an invalid memory "
      "access\\): it is damaged or not what its name says\n$");
}

TEST_F(ReaderCrashDeathTest, TheLineReachesTheUserWhileTheLibraryOutputIsCaptured) {
  EXPECT_EXIT(
      {
        installReaderCrashHandler();
        ReadingFile reading("a.mha");
        detail::LibraryOutput captured;
        std::fputs("MetaIO chatter\n", stderr);
        std::fflush(stderr);
        std::raise(SIGABRT);
      },
      ::testing::ExitedWithCode(2), "^error: a\\.mha: the reader crashed on this file \\(SIGABRT");
}

TEST_F(ReaderCrashDeathTest, TheInnerFileIsNamedThenTheOuterOneAgain) {
  EXPECT_EXIT(
      {
        installReaderCrashHandler();
        ReadingFile session("session");
        { ReadingFile mesh("session/curved.ply"); }
        std::raise(SIGFPE);
      },
      ::testing::ExitedWithCode(2), "^error: session: the reader crashed on this file \\(SIGFPE");
  EXPECT_EXIT(
      {
        installReaderCrashHandler();
        ReadingFile session("session");
        ReadingFile mesh("session/curved.ply");
        std::raise(SIGBUS);
      },
      ::testing::ExitedWithCode(2), "^error: session/curved\\.ply: the reader crashed");
}

TEST_F(ReaderCrashDeathTest, AReadOnAnotherThreadDoesNotNameThisThreadsCrash) {
  EXPECT_EXIT(
      {
        installReaderCrashHandler();
        std::atomic<bool> marked{false};
        std::thread reader([&] {
          ReadingFile other("other.nrrd");
          marked = true;
          for (;;) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        });
        reader.detach();
        while (!marked) std::this_thread::yield();
        std::raise(SIGSEGV);
      },
      ::testing::KilledBySignal(SIGSEGV), "");
}

TEST_F(ReaderCrashDeathTest, OutsideAReadTheSignalStillKills) {
  EXPECT_EXIT(
      {
        installReaderCrashHandler();
        { ReadingFile done("done.nrrd"); }
        std::raise(SIGSEGV);
      },
      ::testing::KilledBySignal(SIGSEGV), "");
}

}  // namespace
}  // namespace thinvol
