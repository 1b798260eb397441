// TiffStackSource: a folder of numbered 2-D TIFF slices, or one multi-page
// TIFF, read lazily with libtiff. Opening walks the directory (IFD) chains and
// checks every page's header; a chunk is one band of strips or one tile of one
// page, and reading it decodes only those strips or tiles.
//
// The geometry is what loadVolume (ITK's TIFF reader) gives for the same input:
// slices ordered by name with digit runs compared as numbers, reduced-resolution
// and mask pages skipped, x/y spacing from the first page's resolution tags
// (inch or centimetre units, else 1), z spacing 1, origin 0, identity direction,
// rows flipped top-down in files whose first page is ORIENTATION_BOTLEFT.
//
// libtiff handles are not thread-safe: reads borrow one from a pool of at most
// kMaxOpenFiles (LRU over all files), since reopening costs ~100 us against
// ~10 us for reading an 8 KiB strip. Pages are reached by their IFD offset
// (TIFFSetSubDirectory), recorded at open, not by walking the chain again.
#include <tiffio.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <condition_variable>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <limits>
#include <list>
#include <mutex>
#include <new>
#include <thread>
#include <unordered_set>

#include "SourceFactories.hpp"
#include "TiffPage.hpp"
#include "VolumeIOInternal.hpp"

namespace thinvol::source {

namespace {

using tiffpage::describePage;
using tiffpage::Handle;
using tiffpage::openHandle;
using tiffpage::PageInfo;
using tiffpage::PageLayout;
using volio::fileSize;
using volio::naturalLess;

constexpr std::size_t kMaxOpenFiles = 64;     // libtiff handles kept open, all files together
constexpr std::uint64_t kMaxPages = 1000000;  // pages of one source
// The least bytes a page's IFD occupies (entry count, ImageWidth, ImageLength
// and StripOffsets entries, next offset): a file cannot hold more pages.
constexpr std::uint64_t kMinIfdBytes = 2 + 3 * 12 + 4;
// Small strips are grouped into chunks of about kChunkRows rows (the height of
// the renderer's 64^3 bricks), at most kMaxGroupBytes: libtiff chops
// single-strip uncompressed images into 8 KiB strips, and a chunk per strip
// costs ~10 us of overhead each, while taller chunks make a 64^3 box read
// more rows than it needs (measured: a 64^3 box from 512^2 uint16 slices takes
// 9 ms of CPU with 64-row chunks, 41 ms with whole-slice chunks; whole-volume
// reads cost the same either way).
constexpr std::uint64_t kChunkRows = 64;
constexpr std::uint64_t kMaxGroupBytes = 1u << 20;
constexpr unsigned kMaxWorkers = 8;

bool hasTiffExtension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".tif" || ext == ".tiff";
}

bool isSliceEntry(const std::filesystem::directory_entry& entry) {  // hidden files skipped
  std::error_code ec;
  return entry.path().filename().string().rfind('.', 0) != 0 && entry.is_regular_file(ec) &&
         hasTiffExtension(entry.path());
}

std::vector<std::string> sliceFiles(const std::filesystem::path& folder) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
    if (isSliceEntry(entry)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end(), naturalLess);
  std::vector<std::string> paths;
  for (const std::string& n : names) paths.push_back((folder / n).string());
  return paths;
}

Error prefixed(Error e, const std::string& where, const std::string& prefix) {
  e.where = where;
  e.what = prefix + e.what;
  return e;
}

struct Page {
  std::uint32_t file = 0;
  std::uint32_t layout = 0;  // index into the source's layouts
  std::uint64_t dir = 0;     // offset of its IFD
};

class TiffStackSource final : public VolumeSource {
 public:
  TiffStackSource(std::string name, std::string format, VoxelType type, SourceLevel level,
                  std::vector<std::string> files, std::vector<Page> pages,
                  std::vector<PageLayout> layouts, std::uint64_t maxAlloc)
      : files_(std::move(files)),
        pages_(std::move(pages)),
        layouts_(std::move(layouts)),
        maxAlloc_(maxAlloc) {
    name_ = std::move(name);
    format_ = std::move(format);
    type_ = type;
    levels_.push_back(level);
  }

  std::vector<Result<ChunkData>> readChunks(int level,
                                            std::span<const glm::ivec3> chunks) override {
    CHECK(level == 0);
    glm::ivec3 count = levels_[0].chunkCount();
    for (glm::ivec3 c : chunks)
      CHECK(c.x >= 0 && c.y >= 0 && c.z >= 0 && c.x < count.x && c.y < count.y && c.z < count.z);
    std::vector<Result<ChunkData>> out(chunks.size(), Result<ChunkData>(Error{}));
    // Chunks of different slices decode in parallel; each worker holds one
    // handle at a time.
    unsigned workers = std::min<unsigned>(
        {unsigned(chunks.size()), std::max(1u, std::thread::hardware_concurrency()), kMaxWorkers});
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (std::size_t i = next++; i < chunks.size(); i = next++) {
        try {
          out[i] = readChunk(chunks[i]);
        } catch (const std::bad_alloc&) {
          out[i] = Error{ErrorCode::Internal, name_, "out of memory reading a chunk"};
        }
      }
    };
    std::vector<std::thread> threads;
    for (unsigned t = 1; t < workers; ++t) threads.emplace_back(work);
    work();
    for (std::thread& t : threads) t.join();
    return out;
  }

  // Every page holds all its strips or tiles (damage shows when read).
  ChunkPresence presence(int, glm::ivec3) override { return ChunkPresence::Present; }

  void adopt(std::unique_ptr<Handle> h) {
    std::lock_guard lock(mutex_);
    if (open_ >= kMaxOpenFiles) return;
    ++open_;
    idle_.push_front(std::move(h));
  }

 private:
  std::vector<std::string> files_;
  std::vector<Page> pages_;
  std::vector<PageLayout> layouts_;
  std::uint64_t maxAlloc_;
  std::mutex mutex_;
  std::condition_variable freed_;
  std::list<std::unique_ptr<Handle>> idle_;  // most recently used first
  std::size_t open_ = 0;                     // idle + in use, at most kMaxOpenFiles

  std::string pageName(std::size_t z) const {
    if (files_.size() > 1)
      return "slice '" + std::filesystem::path(files_[pages_[z].file]).filename().string() + "'";
    return "page " + std::to_string(z);
  }

  Result<std::unique_ptr<Handle>> acquire(std::uint32_t file) {
    std::unique_ptr<Handle> evicted;
    {
      std::unique_lock lock(mutex_);
      for (;;) {
        auto it =
            std::find_if(idle_.begin(), idle_.end(), [&](auto& h) { return h->file == file; });
        if (it != idle_.end()) {
          std::unique_ptr<Handle> h = std::move(*it);
          idle_.erase(it);
          return h;
        }
        if (open_ < kMaxOpenFiles) {
          ++open_;
          break;
        }
        if (!idle_.empty()) {  // reuse the least recently used slot
          evicted = std::move(idle_.back());
          idle_.pop_back();
          break;
        }
        freed_.wait(lock);  // every handle is in use by another thread
      }
    }
    evicted.reset();  // TIFFClose outside the lock
    auto h = openHandle(files_[file], file, maxAlloc_);
    if (!h.ok()) release(nullptr, false);
    return h;
  }

  void release(std::unique_ptr<Handle> h, bool keep) {
    {
      std::lock_guard lock(mutex_);
      if (keep && h) {
        idle_.push_front(std::move(h));
      } else {
        --open_;
      }
    }
    freed_.notify_one();
    // h (when not kept) closes here, outside the lock.
  }

  Result<ChunkData> readChunk(glm::ivec3 c) {
    const Page& page = pages_[std::size_t(c.z)];
    const std::string at = pageName(std::size_t(c.z)) + ": ";
    auto acquired = acquire(page.file);
    if (!acquired.ok()) return prefixed(acquired.error(), name_, at);
    std::unique_ptr<Handle> h = std::move(*acquired);
    Result<ChunkData> r = decode(*h, page, c);
    release(std::move(h), r.ok());
    return r.ok() ? std::move(r) : Result<ChunkData>(prefixed(r.error(), name_, at));
  }

  // Moves the handle to the page's IFD and checks that the page still has the
  // header it had when the source was opened (the files may have changed).
  Result<void> select(Handle& h, const Page& page) {
    h.clear();
    if (TIFFCurrentDirOffset(h.tif) != page.dir && !TIFFSetSubDirectory(h.tif, page.dir))
      return badInput({}, "cannot read its directory: " + h.reason("unknown error"));
    if (h.checkedDir == page.dir) return {};
    auto info = describePage(h.tif, std::numeric_limits<std::uint64_t>::max(),
                             layouts_[page.layout].bottomUp);
    const SourceLevel& l = levels_[0];
    if (!info.ok() || info->skip || info->width != std::uint32_t(l.dims.x) ||
        info->height != std::uint32_t(l.dims.y) || info->type != type_ ||
        !(info->layout == layouts_[page.layout]))
      return badInput({}, "the file changed since the stack was opened");
    h.checkedDir = page.dir;
    return {};
  }

  Result<ChunkData> decode(Handle& h, const Page& page, glm::ivec3 c) {
    TV_TRY(select(h, page));
    const SourceLevel& l = levels_[0];
    const PageLayout& lay = layouts_[page.layout];
    const std::size_t bpp = bytesPerVoxel(type_);
    const std::int64_t W = l.dims.x, H = l.dims.y, CW = l.chunk.x, CH = l.chunk.y;
    const std::int64_t x0 = c.x * CW, x1 = std::min(x0 + CW, W);
    const std::int64_t y0 = c.y * CH, y1 = std::min(y0 + CH, H);
    // File rows holding volume rows [y0, y1).
    const std::int64_t r0 = lay.bottomUp ? H - y1 : y0, r1 = lay.bottomUp ? H - y0 : y1;
    const std::int64_t bw = lay.blockW, bh = lay.blockH;
    std::vector<std::byte> out(std::size_t(l.chunkVoxels()) * bpp);
    const std::int64_t bx0 = lay.tiled ? x0 / bw : 0, bx1 = lay.tiled ? (x1 - 1) / bw : 0;
    for (std::int64_t by = r0 / bh; by <= (r1 - 1) / bh; ++by) {
      const std::int64_t br0 = by * bh, br1 = std::min(br0 + bh, H);
      for (std::int64_t bx = bx0; bx <= bx1; ++bx) {
        const std::int64_t bc0 = bx * bw, bc1 = std::min(bc0 + bw, W);
        // Tiles are stored whole (padded); the last strip is shorter.
        const std::size_t blockBytes =
            std::size_t(bw) * std::size_t(lay.tiled ? bh : br1 - br0) * bpp;
        // Decode straight into the chunk when the block is a run of its rows.
        bool direct = !lay.bottomUp && bw == CW && bc0 == x0 && br0 >= y0 && br0 + bh <= y0 + CH;
        std::byte* dst = nullptr;
        if (direct) {
          dst = out.data() + std::size_t(br0 - y0) * std::size_t(CW) * bpp;
        } else {
          h.staging.resize(blockBytes);
          dst = h.staging.data();
        }
        h.clear();
        tmsize_t got =
            lay.tiled
                ? TIFFReadEncodedTile(
                      h.tif, TIFFComputeTile(h.tif, std::uint32_t(bc0), std::uint32_t(br0), 0, 0),
                      dst, tmsize_t(blockBytes))
                : TIFFReadEncodedStrip(h.tif, TIFFComputeStrip(h.tif, std::uint32_t(br0), 0), dst,
                                       tmsize_t(blockBytes));
        if (got != tmsize_t(blockBytes))
          return badInput({}, std::string("cannot read ") + (lay.tiled ? "tile" : "strip") +
                                  " at row " + std::to_string(br0) + ": " +
                                  h.reason("short or damaged data"));
        if (direct) continue;
        const std::int64_t cx0 = std::max(x0, bc0), cx1 = std::min(x1, bc1);
        for (std::int64_t r = std::max(r0, br0); r < std::min(r1, br1); ++r) {
          std::int64_t y = lay.bottomUp ? H - 1 - r : r;
          std::size_t to = std::size_t((y - y0) * CW + (cx0 - x0)) * bpp;
          std::size_t from = std::size_t((r - br0) * bw + (cx0 - bc0)) * bpp;
          std::memcpy(out.data() + to, h.staging.data() + from, std::size_t(cx1 - cx0) * bpp);
        }
      }
    }
    return ChunkData(std::move(out));
  }
};

// x/y spacing from the resolution tags exactly as ITK's TIFF reader computes
// it: a float resolution (1 when absent), used only with inch or cm units.
glm::dvec3 spacingOf(TIFF* tif) {
  float xres = 1.0f, yres = 1.0f;
  std::uint16_t unit = RESUNIT_NONE;
  TIFFGetField(tif, TIFFTAG_XRESOLUTION, &xres);
  TIFFGetField(tif, TIFFTAG_YRESOLUTION, &yres);
  TIFFGetField(tif, TIFFTAG_RESOLUTIONUNIT, &unit);
  glm::dvec3 s(1.0);
  if (unit > 0 && xres > 0 && yres > 0) {
    if (unit == RESUNIT_INCH) s = glm::dvec3(25.4 / xres, 25.4 / yres, 1.0);
    if (unit == RESUNIT_CENTIMETER) s = glm::dvec3(10.0 / xres, 10.0 / yres, 1.0);
  }
  return s;
}

}  // namespace

bool looksLikeTiffStack(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    for (const auto& entry : std::filesystem::directory_iterator(path, ec))
      if (isSliceEntry(entry)) return true;
    return false;
  }
  if (!std::filesystem::is_regular_file(path, ec) || !hasTiffExtension(path)) return false;
  unsigned char m[4] = {0, 0, 0, 0};
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  std::size_t n = std::fread(m, 1, 4, f);
  std::fclose(f);
  // "II" or "MM", then 42 (classic) or 43 (BigTIFF) in that byte order.
  return n == 4 && ((m[0] == 'I' && m[1] == 'I' && (m[2] == 42 || m[2] == 43) && m[3] == 0) ||
                    (m[0] == 'M' && m[1] == 'M' && m[2] == 0 && (m[3] == 42 || m[3] == 43)));
}

Result<std::unique_ptr<VolumeSource>> openTiffStack(const std::filesystem::path& path,
                                                    const SourceOptions& options) {
  const std::string where = path.string();
  std::error_code ec;
  std::vector<std::string> files;
  std::string format;
  if (std::filesystem::is_directory(path, ec)) {
    files = sliceFiles(path);
    format = "tiff stack";
    if (files.empty()) return badInput(where, "folder holds no .tif/.tiff slices");
  } else if (std::filesystem::is_regular_file(path, ec)) {
    files = {where};
    format = "multi-page tiff";
  } else {
    return ioError(where, "no such file or folder");
  }
  if (files.size() > kMaxPages)
    return badInput(where, std::to_string(files.size()) + " slices, more than the limit of " +
                               std::to_string(kMaxPages));
  // libtiff's own allocations (offset arrays, codec state) stay bounded too.
  const std::uint64_t maxAlloc = std::max<std::uint64_t>(options.maxChunkBytes, 256u << 20);
  std::vector<Page> pages;
  std::vector<PageLayout> layouts;
  std::vector<std::unique_ptr<Handle>> keep;
  PageInfo first;
  std::string firstShape;  // "slice 'a.tif' is 512x512 uint16", for mismatches
  glm::dvec3 spacing(1.0);
  for (std::uint32_t f = 0; f < files.size(); ++f) {
    const std::string name = std::filesystem::path(files[f]).filename().string();
    const std::string prefix = files.size() > 1 ? "slice '" + name + "': " : "";
    auto opened = openHandle(files[f], f, maxAlloc);
    if (!opened.ok()) return prefixed(opened.error(), where, prefix);
    std::unique_ptr<Handle> h = std::move(*opened);
    const std::uint64_t bytes = fileSize(files[f]);
    std::unordered_set<std::uint64_t> visited;
    std::uint64_t filePages = 0;
    bool bottomUp = false;
    for (std::uint64_t dir = 0;; ++dir) {
      std::uint64_t offset = TIFFCurrentDirOffset(h->tif);
      if (!visited.insert(offset).second)
        return badInput(
            where, prefix + "the directory chain loops back to offset " + std::to_string(offset));
      if ((dir + 1) * kMinIfdBytes > bytes)
        return badInput(where, prefix + "more directories than a file of " + std::to_string(bytes) +
                                   " bytes can hold");
      if (dir == 0) {
        std::uint16_t orientation = ORIENTATION_TOPLEFT;
        TIFFGetFieldDefaulted(h->tif, TIFFTAG_ORIENTATION, &orientation);
        if (orientation != ORIENTATION_TOPLEFT && orientation != ORIENTATION_BOTLEFT)
          return Error{ErrorCode::Unsupported, where,
                       prefix + "orientation " + std::to_string(orientation) +
                           "; only top-left and bottom-left are supported"};
        bottomUp = orientation == ORIENTATION_BOTLEFT;
      }
      auto info = describePage(h->tif, options.maxChunkBytes, bottomUp);
      const std::string at =
          prefix + (files.size() == 1 ? "page " + std::to_string(dir) + ": " : "");
      if (!info.ok()) return prefixed(info.error(), where, at);
      if (!info->skip) {
        auto shape = [&](const PageInfo& p) {
          return (files.size() > 1 ? "slice '" + name + "'" : "page " + std::to_string(dir)) +
                 " is " + std::to_string(p.width) + "x" + std::to_string(p.height) + " " +
                 std::string(toString(p.type));
        };
        if (pages.empty()) {
          first = *info;
          firstShape = shape(first);
          spacing = spacingOf(h->tif);
        } else if (info->width != first.width || info->height != first.height ||
                   info->type != first.type) {
          return badInput(where, shape(*info) + ", " + firstShape);
        }
        if (pages.size() >= kMaxPages)
          return badInput(where, "more than " + std::to_string(kMaxPages) + " pages");
        auto it = std::find(layouts.begin(), layouts.end(), info->layout);
        if (it == layouts.end()) it = layouts.insert(layouts.end(), info->layout);
        pages.push_back({f, std::uint32_t(it - layouts.begin()), offset});
        ++filePages;
      }
      if (TIFFLastDirectory(h->tif)) break;
      h->clear();
      if (!TIFFReadDirectory(h->tif))
        return badInput(where, prefix + "cannot read directory " + std::to_string(dir + 1) + ": " +
                                   h->reason("damaged directory chain"));
    }
    if (filePages == 0) return badInput(where, prefix + "no full-resolution image in the file");
    // Compressed strips cannot expand beyond kMaxCompressionRatio (the rule
    // loadVolume applies): a tiny file cannot declare a huge image.
    auto declared = volio::checkedProduct(where, filePages, first.width, first.height,
                                          bytesPerVoxel(first.type));
    if (!declared.ok()) return declared.error();
    auto ratio = volio::checkCompressed(where, *declared, bytes);
    if (!ratio.ok()) return prefixed(ratio.error(), where, prefix);
    if (keep.size() < kMaxOpenFiles) keep.push_back(std::move(h));
  }
  std::array<std::uint64_t, 3> dims{first.width, first.height, pages.size()};
  TV_TRY(volio::checkGeometry(where, dims, spacing, glm::dvec3(0.0), glm::dmat3(1.0)));

  SourceLevel level;
  level.dims = glm::ivec3(int(first.width), int(first.height), int(pages.size()));
  level.spacing = spacing;
  const PageLayout& lay = layouts[pages[0].layout];
  if (lay.tiled) {
    level.chunk = glm::ivec3(int(lay.blockW), int(lay.blockH), 1);
  } else {
    // Whole strips, grouped (see kChunkRows); a strip is never split.
    std::uint64_t stripBytes = std::uint64_t(lay.blockW) * lay.blockH * bytesPerVoxel(first.type);
    std::uint64_t byRows = (kChunkRows + lay.blockH - 1) / lay.blockH;
    std::uint64_t byBytes = std::min(kMaxGroupBytes, options.maxChunkBytes) / stripBytes;
    std::uint64_t group = std::max<std::uint64_t>(1, std::min(byRows, byBytes));
    level.chunk = glm::ivec3(int(first.width),
                             int(std::min<std::uint64_t>(first.height, group * lay.blockH)), 1);
  }
  auto source =
      std::make_unique<TiffStackSource>(where, format, first.type, level, std::move(files),
                                        std::move(pages), std::move(layouts), maxAlloc);
  for (auto& h : keep) source->adopt(std::move(h));
  return std::unique_ptr<VolumeSource>(std::move(source));
}

}  // namespace thinvol::source
