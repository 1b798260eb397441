// VolumeSource's box and level reads, the in-memory source and the dispatch
// of openVolumeSource to the lazy readers.
#include "scene/VolumeSource.hpp"

#include <algorithm>
#include <cstring>

#include "SourceFactories.hpp"
#include "scene/ByteStore.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol {
namespace {

// Chunks read per readChunks call inside readBox: bounds the decoded bytes
// held at once while still letting a source read many in parallel.
constexpr std::size_t kChunksPerBatch = 64;

// One voxel of `type` holding v (rounded and clamped like Volume::setVoxel).
void storeValue(VoxelType type, double v, std::byte* dst) {
  Volume one(glm::ivec3(1), type);
  one.setVoxel(0, 0, 0, v);
  std::memcpy(dst, one.bytes().data(), bytesPerVoxel(type));
}

// Copies the overlap of a chunk (origin chunkLo, shape `shape`; nullptr =
// fill) with the box [lo, hi) into the box buffer.
void copyOverlap(const std::byte* chunk, glm::ivec3 chunkLo, glm::ivec3 shape, glm::ivec3 lo,
                 glm::ivec3 hi, std::size_t voxelBytes, const std::byte* fill, std::byte* out) {
  const glm::ivec3 a = glm::max(lo, chunkLo), b = glm::min(hi, chunkLo + shape);
  if (a.x >= b.x || a.y >= b.y || a.z >= b.z) return;
  const glm::ivec3 box = hi - lo;
  const std::size_t run = std::size_t(b.x - a.x) * voxelBytes;
  for (int z = a.z; z < b.z; ++z)
    for (int y = a.y; y < b.y; ++y) {
      std::byte* dst =
          out + ((std::size_t(z - lo.z) * box.y + (y - lo.y)) * box.x + (a.x - lo.x)) * voxelBytes;
      if (chunk) {
        const glm::ivec3 c = glm::ivec3(a.x, y, z) - chunkLo;
        std::memcpy(dst, chunk + ((std::size_t(c.z) * shape.y + c.y) * shape.x + c.x) * voxelBytes,
                    run);
      } else {
        for (std::size_t i = 0; i < run; i += voxelBytes) std::memcpy(dst + i, fill, voxelBytes);
      }
    }
}

class MemorySource final : public VolumeSource {
 public:
  MemorySource(Volume volume, glm::ivec3 chunk, std::string name) : volume_(std::move(volume)) {
    name_ = std::move(name);
    format_ = "in memory";
    type_ = volume_.type();
    SourceLevel l;
    l.dims = volume_.dims();
    l.chunk = glm::max(glm::min(chunk, l.dims), glm::ivec3(1));
    l.spacing = volume_.spacing();
    l.origin = volume_.origin();
    l.direction = volume_.direction();
    levels_.push_back(l);
  }

  std::vector<Result<ChunkData>> readChunks(int level,
                                            std::span<const glm::ivec3> chunks) override {
    CHECK(level == 0);
    const SourceLevel& l = levels_[0];
    const std::size_t vb = bytesPerVoxel(type_);
    std::vector<Result<ChunkData>> out;
    out.reserve(chunks.size());
    for (glm::ivec3 c : chunks) {
      CHECK(glm::all(glm::greaterThanEqual(c, glm::ivec3(0))) &&
            glm::all(glm::lessThan(c, l.chunkCount())));
      std::vector<std::byte> bytes(l.chunkVoxels() * vb);
      copyOverlap(volume_.bytes().data(), glm::ivec3(0), l.dims, c * l.chunk, c * l.chunk + l.chunk,
                  vb, nullptr, bytes.data());
      out.emplace_back(ChunkData(std::move(bytes)));
    }
    return out;
  }

  ChunkPresence presence(int, glm::ivec3) override { return ChunkPresence::Present; }

 private:
  Volume volume_;
};

}  // namespace

Result<void> VolumeSource::readBox(int levelIndex, glm::ivec3 lo, glm::ivec3 hi,
                                   std::span<std::byte> out) {
  const SourceLevel& l = level(levelIndex);
  CHECK(glm::all(glm::greaterThanEqual(lo, glm::ivec3(0))) && glm::all(glm::lessThan(lo, hi)) &&
        glm::all(glm::lessThanEqual(hi, l.dims)));
  const std::size_t vb = bytesPerVoxel(type_);
  const glm::ivec3 box = hi - lo;
  CHECK(out.size() == std::size_t(box.x) * box.y * box.z * vb);
  std::byte fill[8];
  storeValue(type_, fill_, fill);

  const glm::ivec3 c0 = lo / l.chunk, c1 = (hi - 1) / l.chunk;
  std::vector<glm::ivec3> batch;
  auto flush = [&]() -> Result<void> {
    auto results = readChunks(levelIndex, batch);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (!results[i].ok()) return results[i].error();
      const ChunkData& data = results[i].value();
      if (data) CHECK(data->size() == l.chunkVoxels() * vb);
      copyOverlap(data ? data->data() : nullptr, batch[i] * l.chunk, l.chunk, lo, hi, vb, fill,
                  out.data());
    }
    batch.clear();
    return {};
  };
  for (int z = c0.z; z <= c1.z; ++z)
    for (int y = c0.y; y <= c1.y; ++y)
      for (int x = c0.x; x <= c1.x; ++x) {
        batch.emplace_back(x, y, z);
        if (batch.size() == kChunksPerBatch) TV_TRY(flush());
      }
  if (!batch.empty()) TV_TRY(flush());
  return {};
}

Result<Volume> VolumeSource::readLevel(int levelIndex, std::uint64_t maxBytes) {
  return readBoxVolume(levelIndex, glm::ivec3(0), level(levelIndex).dims, maxBytes);
}

Result<Volume> VolumeSource::readBoxVolume(int levelIndex, glm::ivec3 lo, glm::ivec3 hi,
                                           std::uint64_t maxBytes) {
  const SourceLevel& l = level(levelIndex);
  const glm::ivec3 size = hi - lo;
  const std::uint64_t bytes =
      std::uint64_t(size.x) * std::uint64_t(size.y) * std::uint64_t(size.z) * bytesPerVoxel(type_);
  const bool whole = lo == glm::ivec3(0) && hi == l.dims;
  if (bytes > maxBytes)
    return Error{ErrorCode::Unsupported, name_,
                 (whole ? "level " + std::to_string(levelIndex)
                        : "the view's box of level " + std::to_string(levelIndex)) +
                     " needs " + std::to_string(bytes >> 20) +
                     " MiB, more than the memory budget of " + std::to_string(maxBytes >> 20) +
                     " MiB (--max-memory)"};
  Volume volume(size, type_);
  volume.setSpacing(l.spacing);
  volume.setOrigin(l.origin + l.direction * (l.spacing * glm::dvec3(lo)));
  volume.setDirection(l.direction);
  TV_TRY(readBox(levelIndex, lo, hi, volume.bytes()));
  volume.updateStatistics();
  return volume;
}

std::unique_ptr<VolumeSource> makeMemorySource(Volume volume, glm::ivec3 chunk, std::string name) {
  return std::make_unique<MemorySource>(std::move(volume), chunk, std::move(name));
}

bool isChunkedSourcePath(const std::string& pathOrUrl) {
  // Every URL is read as a Zarr store (the only remote format).
  if (source::looksLikeZarr(pathOrUrl)) return true;
  const std::filesystem::path path(pathOrUrl);
  return source::looksLikeTiffStack(path) || source::looksLikeMappedRaw(path);
}

Result<std::unique_ptr<VolumeSource>> openVolumeSource(const std::string& pathOrUrl,
                                                       const SourceOptions& options) {
  if (source::looksLikeZarr(pathOrUrl)) return source::openZarr(pathOrUrl, options);
  const std::filesystem::path path(pathOrUrl);
  if (source::looksLikeTiffStack(path)) return source::openTiffStack(path, options);
  if (source::looksLikeMappedRaw(path)) return source::openMappedRaw(path, options);
  VolumeLoadOptions load;
  load.maxMemoryBytes = options.maxMemoryBytes;
  auto volume = loadVolume(pathOrUrl, load);
  if (!volume.ok()) return volume.error();
  return makeMemorySource(std::move(volume).value(), glm::ivec3(64), pathOrUrl);
}

}  // namespace thinvol
