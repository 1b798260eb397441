// A crash inside a third-party reader (ITK, GDCM, libtiff, OpenMesh) on a
// hostile file is still the file's fault: the user is owed the one line
// `error: <file>: ...` and exit code 2, not a bare "Segmentation fault" or,
// while the reader's own chatter is being captured, nothing at all.
//
// installReaderCrashHandler() (once, from main; never in the sanitizer or
// fuzz builds' own processes, which want the crash) catches SIGSEGV, SIGBUS,
// SIGFPE, SIGILL and SIGABRT on an alternate stack. While a reader runs
// under ReadingFile, the handler writes that one line to the user's
// standard error (the real one, even when descriptor 2 is redirected for
// the capture) and exits with 2; outside a read it restores the default
// action and re-raises, so our own bugs still crash loudly.
#pragma once

#include <string>
#include <string_view>

namespace thinvol {

void installReaderCrashHandler();
// False in the ASan builds, where installReaderCrashHandler does nothing.
bool readerCrashHandlerAvailable();
// True in the ASan builds (scripts/sanitize.sh, scripts/fuzz.sh, the asan
// preset): no address-space limits there, and peak RSS holds ASan's shadow
// memory and quarantine.
bool sanitizedBuild();
// "SIGSEGV, an invalid memory access", ...: a fatal signal for a message
// (async-signal-safe: a constant string).
const char* fatalSignalText(int sig);

// Marks what this thread runs from here to the end of the scope as a read
// of `file` (nested: the inner name until it ends, then the outer one again).
class ReadingFile {
 public:
  explicit ReadingFile(std::string_view file);
  ~ReadingFile();
  ReadingFile(const ReadingFile&) = delete;
  ReadingFile& operator=(const ReadingFile&) = delete;

 private:
  static void mark(std::string_view file, int depth);
  int depthBefore_ = 0;
  std::string previous_;
};

// The descriptor the handler writes to: 2 unless a capture moved the user's
// stderr elsewhere (LibraryOutput sets it while it runs; -1 restores 2).
void setUserStderr(int fd);

}  // namespace thinvol
