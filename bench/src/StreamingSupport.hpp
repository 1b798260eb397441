// The streaming part's instruments: a VolumeSource that counts what passes
// through it, the process's memory (VmRSS, VmHWM and its reset) and the
// bytes a store holds on disk.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "scene/Shell.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol::bench {

struct BenchContext;

// The thin view of the shell from the source's bricks through the GPU
// brick pool (ctx.gpu must be set): the first image (coarsest level), the
// refining frames and the full-resolution image (StreamingRender.cpp).
Result<nlohmann::json> renderStreamed(BenchContext& ctx, VolumeSource& source, const Shell& shell,
                                      std::uint64_t cacheBytes, int width, double tfMin,
                                      double tfMax);

// Forwards to another source (same levels, type, fill) and counts chunks
// read, chunks with data and their decoded bytes. Thread-safe.
class CountingSource final : public VolumeSource {
 public:
  explicit CountingSource(VolumeSource& inner);
  std::vector<Result<ChunkData>> readChunks(int level, std::span<const glm::ivec3> chunks) override;
  ChunkPresence presence(int level, glm::ivec3 chunk) override {
    return inner_.presence(level, chunk);
  }
  struct Counts {
    std::uint64_t chunks = 0, present = 0, bytes = 0;
  };
  Counts counts() const { return {chunks_.load(), present_.load(), bytes_.load()}; }

 private:
  VolumeSource& inner_;
  std::atomic<std::uint64_t> chunks_{0}, present_{0}, bytes_{0};
};

struct ProcessMemory {
  std::uint64_t rssBytes = 0, peakBytes = 0;  // VmRSS, VmHWM
  bool peakWasReset = false;                  // the last resetPeakRss() took
};
ProcessMemory processMemory();
// Resets VmHWM to the current RSS (writes 5 to /proc/self/clear_refs).
void resetPeakRss();

// Bytes of the regular files under dir.
std::uint64_t directoryBytes(const std::filesystem::path& dir);

}  // namespace thinvol::bench
