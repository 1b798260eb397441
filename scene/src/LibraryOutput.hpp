// What third-party readers print: ITK's MetaIO writes its complaints to
// std::cerr (and some to std::cout), niftilib and libtiff's defaults to the C
// stderr, OpenMesh's PLY reader to std::cerr past its own logger. The user
// is owed one `error: <file>: <what>` line, so while a library call runs
// all of it is taken (the C++ streams' buffers swapped, file descriptor 2
// pointed at a temporary file) and handed back as text, for the caller to
// fold into its message or drop. Other threads writing to stderr during the
// call are taken too (the swap is not synchronised with them), so only
// short reads of headers and files run under it. Private to scene.
#pragma once

#include <sstream>
#include <string>

namespace thinvol::detail {

class LibraryOutput {
 public:
  LibraryOutput();
  ~LibraryOutput();
  LibraryOutput(const LibraryOutput&) = delete;
  LibraryOutput& operator=(const LibraryOutput&) = delete;

  // Ends the capture (idempotent) and returns everything taken.
  std::string take();
  // The first non-empty line taken, trimmed (ends the capture).
  std::string firstLine();

 private:
  void restore();
  std::ostringstream text_;
  std::streambuf* oldErr_ = nullptr;
  std::streambuf* oldOut_ = nullptr;
  int savedFd_ = -1;
  int tmpFd_ = -1;
  std::string taken_;
  bool active_ = false;
};

}  // namespace thinvol::detail
