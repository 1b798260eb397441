// VolumeSource: a volume that is read on request, a box or a chunk at a time,
// at one of several resolution levels (OME-Zarr multiscales, TIFF stacks,
// memory-mapped raw files, procedural volumes). Nothing here reads the whole
// volume unless asked to (readLevel), so a 2 TB scan opens in milliseconds.
//
// Axes: our x, y, z are the fastest, middle and slowest axes of the stored
// array (OME-Zarr's x, y, z; a TIFF stack's columns, rows, slices), as in
// Volume. Voxels are delivered in the source's VoxelType, native byte order,
// x fastest.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Result.hpp"
#include "scene/Volume.hpp"

namespace thinvol {

struct SourceLevel {
  glm::ivec3 dims{0};   // voxels along x, y, z
  glm::ivec3 chunk{0};  // the chunk shape along x, y, z (the unit of I/O)
  // Physical placement (spec §2, LPS mm): voxel (i,j,k) sits at
  // origin + direction * diag(spacing) * (i,j,k).
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  glm::dmat3 direction{1.0};

  glm::ivec3 chunkCount() const { return (dims + chunk - 1) / chunk; }
  std::uint64_t voxelCount() const { return std::uint64_t(dims.x) * dims.y * dims.z; }
  std::uint64_t chunkVoxels() const { return std::uint64_t(chunk.x) * chunk.y * chunk.z; }
};

enum class ChunkPresence : std::uint8_t {
  Unknown,  // not known without reading it
  Absent,   // not stored: every voxel is the fill value
  Present,
};

// A decoded chunk: level.chunkVoxels() voxels of the source's type, x fastest,
// the full chunk shape (voxels beyond the level's dims are unspecified).
// nullopt: the chunk is absent, every voxel is the fill value.
using ChunkData = std::optional<std::vector<std::byte>>;

class VolumeSource {
 public:
  virtual ~VolumeSource() = default;
  VolumeSource() = default;
  VolumeSource(const VolumeSource&) = delete;
  VolumeSource& operator=(const VolumeSource&) = delete;

  // The path or URL it reads, for messages ("error: <name>: ...").
  const std::string& name() const { return name_; }
  // "ome-zarr v2", "zarr v3", "tiff stack", "raw (mapped)", "procedural", ...
  const std::string& format() const { return format_; }
  VoxelType type() const { return type_; }
  double fillValue() const { return fill_; }
  int levelCount() const { return int(levels_.size()); }
  const SourceLevel& level(int l) const { return levels_.at(std::size_t(l)); }

  // Reads chunks of one level; results in request order. Sources that can
  // read in parallel (HTTP, several files) do. Thread-safe. A chunk index
  // outside level(l).chunkCount() is a programming error (CHECK).
  virtual std::vector<Result<ChunkData>> readChunks(int level,
                                                    std::span<const glm::ivec3> chunks) = 0;

  // Whether a chunk is stored, when the source knows without reading its
  // data (a file listing, a shard index already read). Thread-safe.
  virtual ChunkPresence presence(int level, glm::ivec3 chunk) {
    (void)level;
    (void)chunk;
    return ChunkPresence::Unknown;
  }

  // Voxels [lo, hi) of a level (0 <= lo < hi <= dims, CHECKed) into out
  // (x fastest, (hi - lo) voxels of type()), through readChunks.
  Result<void> readBox(int level, glm::ivec3 lo, glm::ivec3 hi, std::span<std::byte> out);

  // A whole level as an in-core Volume with its statistics, refused when it
  // needs more than maxBytes.
  Result<Volume> readLevel(int level, std::uint64_t maxBytes);
  // Voxels [lo, hi) of a level as an in-core Volume placed where they lie
  // (its origin at voxel lo), refused above maxBytes.
  Result<Volume> readBoxVolume(int level, glm::ivec3 lo, glm::ivec3 hi, std::uint64_t maxBytes);

 protected:
  std::string name_;
  std::string format_;
  VoxelType type_ = VoxelType::U8;
  double fill_ = 0.0;
  std::vector<SourceLevel> levels_;  // level 0 is the finest
};

// True when path names something openVolumeSource reads lazily: an OME-Zarr
// or Zarr array (folder or http(s) URL), a TIFF stack (folder of slices or a
// multi-page TIFF), or an uncompressed NRRD / MetaImage / raw file.
bool isChunkedSourcePath(const std::string& pathOrUrl);

struct SourceOptions {
  // Bytes of the largest single chunk or metadata object we agree to read.
  std::uint64_t maxChunkBytes = std::uint64_t(1) << 30;
  // Volumes that cannot be read lazily (NIfTI, DICOM, compressed NRRD) are
  // read whole with loadVolume within this budget (0: defaultMemoryBudget()).
  std::uint64_t maxMemoryBytes = 0;
  // http(s) stores: a disk cache of what was fetched (empty: none), and
  // its size limit.
  std::string cacheDir;
  std::uint64_t cacheDirBytes = std::uint64_t(10) << 30;
};

// An in-core volume as a source (one level, the given chunk shape): for
// volumes ITK reads whole (NIfTI, DICOM, compressed NRRD) and for tests.
std::unique_ptr<VolumeSource> makeMemorySource(Volume volume, glm::ivec3 chunk = glm::ivec3(64),
                                               std::string name = "memory");

// Opens a volume by path or URL: lazily when isChunkedSourcePath says so,
// else read whole by loadVolume (within options.maxMemoryBytes) and served
// from memory. Errors are one line, where = the path or URL.
Result<std::unique_ptr<VolumeSource>> openVolumeSource(const std::string& pathOrUrl,
                                                       const SourceOptions& options = {});

}  // namespace thinvol
