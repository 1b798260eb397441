// MappedRawSource: uncompressed NRRD (attached or detached data) and MetaImage
// (.mha with LOCAL data, .mhd naming one raw file) read through a read-only
// memory mapping, a chunk at a time.
//
// The headers are parsed by MappedRawHeader.cpp, not by ITK, because ITK
// reads these formats whole; here the sizes they declare are checked against
// the data file's size before anything is mapped.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "MappedRawHeader.hpp"
#include "SourceFactories.hpp"
#include "VolumeIOInternal.hpp"

namespace thinvol::source {

namespace {

constexpr std::size_t kProbeBytes = 64u << 10;  // looksLikeMappedRaw reads no more
// Chunks are 64^3 (clamped to the dims), the renderer's brick: a 64^3 box
// copies one chunk's worth instead of whole rows. Measured on 512^3 uint16,
// page cache warm: a 64^3 box costs 4.3 ms of CPU with 64^3 chunks, 7.6-11.6 ms
// with (dims.x, 64, 16) slabs; whole-volume reads cost the same (~0.3 s). Only
// a cold, sequential whole-volume read favours slabs (readahead), ~2x.
constexpr int kChunkEdge = 64;

class MappedRawSource final : public VolumeSource {
 public:
  MappedRawSource(std::string name, const RawLayout& layout, int fd, const std::byte* map,
                  std::size_t mapBytes, std::uint64_t dataOffset, std::uint64_t needed)
      : fd_(fd), map_(map), mapBytes_(mapBytes), data_(map + dataOffset), needed_(needed) {
    name_ = std::move(name);
    format_ = "raw (mapped)";
    type_ = layout.type;
    swap_ =
        bytesPerVoxel(type_) > 1 && layout.bigEndian != (std::endian::native == std::endian::big);
    SourceLevel l;
    l.dims = glm::ivec3(int(layout.dims[0]), int(layout.dims[1]), int(layout.dims[2]));
    l.chunk = glm::min(l.dims, glm::ivec3(kChunkEdge));
    l.spacing = layout.spacing;
    l.origin = layout.origin;
    l.direction = layout.direction;
    levels_.push_back(l);
  }
  ~MappedRawSource() override {
    ::munmap(const_cast<std::byte*>(map_), mapBytes_);
    ::close(fd_);
  }

  std::vector<Result<ChunkData>> readChunks(int level,
                                            std::span<const glm::ivec3> chunks) override {
    CHECK(level == 0);
    const SourceLevel& l = levels_[0];
    glm::ivec3 count = l.chunkCount();
    for (glm::ivec3 c : chunks)
      CHECK(c.x >= 0 && c.y >= 0 && c.z >= 0 && c.x < count.x && c.y < count.y && c.z < count.z);
    std::vector<Result<ChunkData>> out;
    out.reserve(chunks.size());
    // Touching pages past the end of a file that shrank would raise SIGBUS.
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || std::uint64_t(st.st_size) < needed_) {
      for (std::size_t i = 0; i < chunks.size(); ++i)
        out.push_back(ioError(name_, "the data file shrank since it was opened"));
      return out;
    }
    const std::size_t bpp = bytesPerVoxel(type_), X = std::size_t(l.dims.x),
                      Y = std::size_t(l.dims.y), CX = std::size_t(l.chunk.x),
                      CY = std::size_t(l.chunk.y);
    for (glm::ivec3 c : chunks) {
      glm::ivec3 lo = c * l.chunk, hi = glm::min(lo + l.chunk, l.dims);
      std::vector<std::byte> buf(std::size_t(l.chunkVoxels()) * bpp);
      const std::size_t run = std::size_t(hi.x - lo.x) * bpp;
      for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y) {
          const std::byte* src =
              data_ + ((std::size_t(z) * Y + std::size_t(y)) * X + std::size_t(lo.x)) * bpp;
          std::byte* dst =
              buf.data() + (std::size_t(z - lo.z) * CY + std::size_t(y - lo.y)) * CX * bpp;
          std::memcpy(dst, src, run);
          if (swap_)
            for (std::size_t i = 0; i < run; i += bpp) std::reverse(dst + i, dst + i + bpp);
        }
      out.push_back(ChunkData(std::move(buf)));
    }
    return out;
  }

  ChunkPresence presence(int, glm::ivec3) override { return ChunkPresence::Present; }

 private:
  int fd_;
  const std::byte* map_;
  std::size_t mapBytes_;
  const std::byte* data_;
  std::uint64_t needed_;  // the file must hold at least this many bytes
  bool swap_ = false;
};

}  // namespace

bool looksLikeMappedRaw(const std::filesystem::path& path) {
  std::string name = lower(path.filename().string());
  if (!isNrrdName(name) && !isMetaName(name)) return false;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  return parseHeader(path, kProbeBytes).ok();
}

Result<std::unique_ptr<VolumeSource>> openMappedRaw(const std::filesystem::path& path,
                                                    const SourceOptions& options) {
  (void)options;  // a chunk is at most 64^3 voxels, far below any chunk limit
  const std::string where = path.string();
  std::string name = lower(path.filename().string());
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return ioError(where, "no such file (or not a regular file)");
  if (!isNrrdName(name) && !isMetaName(name))
    return badInput(where, "not a .nrrd, .nhdr, .mha or .mhd file");
  auto parsed = parseHeader(path, kMaxHeaderBytes);
  if (!parsed.ok()) return parsed.error();
  RawLayout& r = *parsed;
  if (r.dim == 2) {
    // One slice: its normal completes the frame, as loadVolume has it.
    glm::dvec3 normal = glm::cross(r.direction[0], r.direction[1]);
    double len = glm::length(normal);
    r.direction[2] = len > 0 ? normal / len : glm::dvec3(0, 0, 1);
  }
  TV_TRY(volio::checkGeometry(where, r.dims, r.spacing, r.origin, r.direction));
  auto bytes = volio::checkedProduct(where, r.dims[0], r.dims[1], r.dims[2], bytesPerVoxel(r.type));
  if (!bytes.ok()) return bytes.error();

  // O_NONBLOCK: a FIFO named as the data file must not block the open.
  struct Fd {
    int fd;
    ~Fd() {
      if (fd >= 0) ::close(fd);
    }
  } file{::open(r.data.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)};
  const int fd = file.fd;
  if (fd < 0)
    return ioError(where, "cannot open the data file '" + r.data.filename().string() +
                              "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
    return badInput(where, "the data file '" + r.data.filename().string() + "' is not a file");
  const std::uint64_t size = std::uint64_t(st.st_size);
  std::uint64_t offset = std::min(r.offset, size);
  // NRRD line skip: that many lines of the data file come first.
  for (std::uint64_t n = 0; n < r.lineSkip; ++n) {
    char buf[4096];
    bool found = false;
    while (!found && offset < size && offset - r.offset < kMaxHeaderBytes) {
      ssize_t got = ::pread(fd, buf, sizeof buf, off_t(offset));
      if (got <= 0) break;
      const char* nl = static_cast<const char*>(std::memchr(buf, '\n', std::size_t(got)));
      offset += nl ? std::uint64_t(nl - buf + 1) : std::uint64_t(got);
      found = nl != nullptr;
    }
    if (!found)
      return badInput(where, "the data file has fewer lines than the line skip of " +
                                 std::to_string(r.lineSkip) + " (within 1 MiB)");
  }
  std::uint64_t end = 0;
  if (r.byteSkip == -1) {  // the voxels are the last bytes of the file (else: truncated below)
    if (size >= *bytes && size - *bytes >= offset) offset = size - *bytes;
  } else if (__builtin_add_overflow(offset, std::uint64_t(r.byteSkip), &offset)) {
    offset = UINT64_MAX;
  }
  if (__builtin_add_overflow(offset, *bytes, &end) || end > size) {
    std::uint64_t held = size > offset ? size - offset : 0;
    return badInput(where, "truncated: header declares " + std::to_string(*bytes) +
                               " bytes of voxel data after " + std::to_string(offset) +
                               " bytes, the data file holds " + std::to_string(held));
  }
  // Map from the page holding the first voxel to the last one.
  const std::uint64_t page = std::uint64_t(::sysconf(_SC_PAGESIZE));
  const std::uint64_t mapStart = offset / page * page;
  const std::size_t mapBytes = std::size_t(std::max<std::uint64_t>(end - mapStart, 1));
  void* map = ::mmap(nullptr, mapBytes, PROT_READ, MAP_SHARED, fd, off_t(mapStart));
  if (map == MAP_FAILED)
    return ioError(where, std::string("cannot map the data file: ") + std::strerror(errno));
  file.fd = -1;  // the source owns it now
  return std::unique_ptr<VolumeSource>(std::make_unique<MappedRawSource>(
      where, r, fd, static_cast<const std::byte*>(map), mapBytes, offset - mapStart, end));
}

}  // namespace thinvol::source
