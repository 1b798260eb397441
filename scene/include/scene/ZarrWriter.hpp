// ZarrWriter: writes a VolumeSource as an OME-Zarr multiscale image, either
// Zarr v2 with OME-NGFF 0.4 or Zarr v3 with OME-NGFF 0.5 (optionally
// sharded), streaming: level 0 is read one z-slab of chunk depth at a time,
// and every coarser level is computed from the slabs of the level above as
// they pass, so memory stays at a few slabs whatever the volume's size.
//
// Layout: the group at `out` (.zgroup + .zattrs, or zarr.json), one array per
// level in out/"0", out/"1", ... ([z][y][x], x fastest, C order, keys with
// "/" separators). Level l+1 is the 2x2x2 mean of level l: integers rounded
// half up, an odd last voxel along an axis averaged with itself (the coarse
// voxel covers it alone), an axis of size 1 is no longer halved.
// NGFF coordinateTransformations per level: scale = spacing x the per-axis
// factor f (2^l where halved), translation = origin + (f - 1) / 2 x spacing,
// the centre of the first coarse voxel, in millimetres.
//
// Slices too large for three slabs in memory (a scroll's 14376 x 7888
// uint16 with 128-deep chunks: 29 GB a slab) are written in tiles instead
// (ZarrWriteOptions::memoryBudget): level 0 a band at a time, every coarser
// level computed from the level above as stored, the same bytes as the
// streaming order; sharded stores need the streaming order.
//
// Chunks whose voxels are all the fill value (0) are not written: a missing
// chunk reads as fill, so the empty air around a scroll costs nothing.
// Chunks and shards are written to "<key>.tmp" and renamed; the group
// metadata is written last, so a store cut short never looks complete.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Result.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol {

enum class ZarrCodecChoice : std::uint8_t { None, BloscLz4, BloscZstd, Zstd };

// "none", "blosc-lz4", "blosc-zstd", "zstd".
std::optional<ZarrCodecChoice> parseZarrCodec(std::string_view text);
std::string_view toString(ZarrCodecChoice codec);

struct ZarrWriteOptions {
  int chunk = 128;  // chunk edge in voxels, 1..512 (clamped to each level's size per axis)
  int levels = 0;   // 0: add levels until the largest dimension is <= chunk; else exactly this many
  ZarrCodecChoice codec = ZarrCodecChoice::BloscLz4;  // blosc clevel 5 byte shuffle; zstd level 3
  int zarrFormat = 2;  // 2: Zarr v2 + NGFF 0.4; 3: Zarr v3 + NGFF 0.5
  int shards = 0;      // Zarr v3 only: shard edge in chunks (sharding_indexed); 0: no shards
  int threads = 0;     // encoding threads; 0: the hardware's concurrency
  std::string name;    // the multiscale's name (default: the source's file name)
  // Set by another thread (a signal handler): the writer stops after the
  // slab at hand with the error "interrupted".
  const std::atomic<bool>* cancel = nullptr;
  // Memory for the writer's buffers (0: defaultMemoryBudget()). When three
  // slabs of whole slices (X x Y x chunk) do not fit, an unsharded store is
  // written in tiles instead: level 0 one box of chunk depth and a band of
  // rows (or of chunk columns) at a time, then each coarser level from the
  // level above read back from the store, with the same voxels and chunks.
  std::uint64_t memoryBudget = 0;
};

struct ZarrLevelInfo {
  glm::ivec3 dims{0};                       // x, y, z
  glm::ivec3 chunk{0};                      // the chunk (inner chunk when sharded), x, y, z
  glm::ivec3 shard{0};                      // the shard in voxels (0 when unsharded)
  glm::dvec3 scale{1.0}, translation{0.0};  // x, y, z, mm
};

struct ZarrWriteStats {
  std::vector<ZarrLevelInfo> levels;
  std::uint64_t chunksWritten = 0;
  std::uint64_t chunksSkipped = 0;  // every voxel the fill value: not stored
  std::uint64_t shardsWritten = 0;
  std::uint64_t bytesWritten = 0;  // chunk and shard files
  std::uint64_t bytesRead = 0;     // level 0 voxels read from the source
  bool tiled = false;              // written in tiles (the slices did not fit memory)
  // What the store cannot say about the source (a non-identity direction:
  // NGFF has none, so the store is written axis-aligned with the source's
  // origin and spacing), one line each.
  std::vector<std::string> notes;
};

using ZarrProgress = std::function<void(double fraction)>;  // 0..1, called from this thread

// Writes level 0 of `in` as an OME-Zarr group at out, which must not exist
// or be an empty folder. On failure out holds a partial store without group
// metadata: the caller removes it (thinvol convert writes into a temporary
// sibling and renames it at the end).
Result<ZarrWriteStats> writeOmeZarr(VolumeSource& in, const std::filesystem::path& out,
                                    const ZarrWriteOptions& options,
                                    const ZarrProgress& progress = {});

}  // namespace thinvol
