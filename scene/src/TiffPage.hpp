// The pages of a TIFF stack, for TiffStackSource.cpp: an open libtiff handle
// that keeps libtiff's messages instead of printing them, and the checked
// description of one page (directory). Private to scene.
#pragma once

#include <tiffio.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "scene/Result.hpp"
#include "scene/Volume.hpp"

namespace thinvol::source::tiffpage {

// One open libtiff handle. Its handlers keep the first error and the first
// warning since the last clear, so nothing reaches stderr and each handle (used
// by one thread at a time) has its own. libtiff 4.5 reports an IFD loop as a
// warning, so a failed call falls back to the warning for its reason.
struct Handle {
  TIFF* tif = nullptr;
  std::uint32_t file = 0;
  std::uint64_t checkedDir = 0;  // the IFD whose header was checked on this handle
  std::string path;
  std::string error, warning;
  std::vector<std::byte> staging;

  Handle() = default;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (tif) TIFFClose(tif);
  }
  void clear() {
    error.clear();
    warning.clear();
  }
  std::string reason(const char* fallback) {
    std::string e = !error.empty() ? error : !warning.empty() ? warning : std::string(fallback);
    clear();
    return e;
  }
};

// Opens path with handlers that keep libtiff's messages in the handle, and
// libtiff's single allocations bounded by maxAlloc.
Result<std::unique_ptr<Handle>> openHandle(const std::string& path, std::uint32_t file,
                                           std::uint64_t maxAlloc);

// How one page stores its voxels. Pages of a source share width, height and
// type; the storage may differ from page to page.
struct PageLayout {
  bool tiled = false;
  bool bottomUp = false;     // ORIENTATION_BOTLEFT: the first row is the bottom one
  std::uint32_t blockW = 0;  // tile width, or the image width for strips
  std::uint32_t blockH = 0;  // tile height, or rows per strip
  bool operator==(const PageLayout&) const = default;
};

struct PageInfo {
  bool skip = false;  // a reduced-resolution or mask page (ITK skips them too)
  std::uint32_t width = 0, height = 0;
  VoxelType type = VoxelType::U8;
  PageLayout layout;
};

// The current directory's header, checked (where is left empty). ITK takes
// the orientation of a file's first directory for all its pages: bottomUp.
Result<PageInfo> describePage(TIFF* tif, std::uint64_t maxChunkBytes, bool bottomUp);

}  // namespace thinvol::source::tiffpage
