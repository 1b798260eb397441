// VolumeStreamer: a chunked VolumeSource drawn through the renderer's brick
// pool (PagedVolume), reading, caching and uploading only the bricks the
// views can sample (scene Residency), never waiting on I/O unless asked to.
//
//   auto s = *VolumeStreamer::create(renderer, source, region, options);
//   every frame:  if (*s->pump()) re-render;      // desktop, XR
//   batch render: s->waitComplete(maxWait);        // render --max-wait
//
// Levels: the coarsest level's bricks (all of them when they are small,
// else its shell set) are requested first and pinned in the pool, so once
// they are resident every fine brick that is not yet there is drawn from
// them; then the "drawn" level's set: the finest level whose set fits the
// pool (level 0 unless --gpu-memory is too small for it). Requests go to a
// ChunkCache whose loader threads read them, coarsest first; a window of at
// most half the cache's budget is requested at a time so that arrived
// chunks are not evicted before their bricks are built. pump() builds the
// bricks whose chunks are resident (no I/O) and uploads them within the
// per-pump budget; the renderer re-renders only when the page table
// changed.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "renderer/PagedVolume.hpp"
#include "scene/Camera.hpp"
#include "scene/ChunkCache.hpp"
#include "scene/Residency.hpp"
#include "scene/Shell.hpp"

namespace thinvol::gpu {

class Renderer;

// What the views sample: the thin view's shell (its set for any camera),
// and for classical views a crop box (its bricks at the drawn level; the
// rest of the volume is drawn from the coarsest level).
struct StreamRegion {
  const Shell* shell = nullptr;  // kept alive by the caller while the region is set
  ResidencyParams params;
  std::optional<Box> box;
};

struct StreamerOptions {
  int brickSize = 32;
  std::uint64_t cacheBytes = 0;     // host chunk cache (0: defaultCacheBudget())
  int loaderThreads = 2;            // chunk readers (each reads a batch at a time)
  VkDeviceSize gpuMemory = 0;       // the pool's limit (0: RendererOptions::gpuMemory)
  VkDeviceSize uploadBytesPerPump = VkDeviceSize(64) << 20;  // voxel bytes one pump() builds
  // And the time one pump() spends building bricks (> 0: it stops after the
  // brick that passes it; the coarsest level is not held to either limit).
  double buildSecondsPerPump = 0.0;
};

struct StreamProgress {
  int drawnLevel = 0;                  // the level the views see at full resolution
  std::uint64_t wanted = 0;            // bricks wanted, every level
  std::uint64_t resident = 0;          // of those, resident in the pool
  std::uint64_t coarseWanted = 0, coarseResident = 0;
  std::uint64_t pendingChunks = 0;     // requested, not yet read
  std::uint64_t bytesRead = 0;         // decoded chunk bytes read since creation
  double bytesPerSecond = 0.0;         // over the last second or so
  std::uint64_t poolBytes = 0;
  std::uint64_t cacheBytes = 0, cacheHighWater = 0;
  bool complete() const { return resident == wanted; }
  double residentFraction() const { return wanted ? double(resident) / double(wanted) : 1.0; }
};

// The brick counts and bytes of a region on a level, before reading.
struct RegionPlan {
  int drawnLevel = 0, coarsestLevel = 0;
  BrickSet drawn, coarse;
  VkDeviceSize poolBytes = 0;  // slots for both sets and a margin, within gpuMemory
};

class VolumeStreamer {
 public:
  // Plans the region (Unsupported when not even the coarsest level's set
  // fits gpuMemory), sets the renderer's paged volume (replacing its volume)
  // and starts reading; nothing is uploaded before the first pump().
  static Result<std::unique_ptr<VolumeStreamer>> create(Renderer& renderer, VolumeSource& source,
                                                        const StreamRegion& region,
                                                        const StreamerOptions& options);
  ~VolumeStreamer();
  VolumeStreamer(const VolumeStreamer&) = delete;
  VolumeStreamer& operator=(const VolumeStreamer&) = delete;

  // The region changed (an edit of the shell, offsets, a crop box): the
  // wanted sets are recomputed within the pool made by create().
  Result<void> setRegion(const StreamRegion& region);

  // Orders the drawn level's requests by what the views see (spec: tiers):
  // bricks near a face in a view first, then near a face within the views
  // widened to twice their size, then the rest of the region. A face is in
  // a view when its projection (M_flat for the thin view, M_curv for a
  // classical one) meets the viewport; its bricks are those its M_curv box,
  // widened by the sampling reach, meets (cheap and loose: this only
  // orders). Call when the views move; the coarsest level always comes
  // first.
  void setViews(std::span<const Camera> views, bool classical);

  // Builds and uploads bricks whose chunks are resident (no I/O, within
  // uploadBytesPerPump) and renews the requests. True when something was
  // uploaded (the next frame must render). A loader's error ends streaming:
  // it is returned once, then pump() does nothing. budgetScale multiplies
  // both per-pump limits (a frame loop whose frames take long may build
  // more in each).
  Result<bool> pump(double budgetScale = 1.0);
  // Pumps until every wanted brick is resident or timeoutSeconds passed
  // (< 0: no limit); onProgress after each pump. True when complete.
  Result<bool> waitComplete(double timeoutSeconds,
                            const std::function<void(const StreamProgress&)>& onProgress = {});

  StreamProgress progress();
  const RegionPlan& plan() const { return plan_; }
  ChunkCache& cache() { return *cache_; }

  // The plan create() would make (tests, check, the messages before reading).
  static Result<RegionPlan> planRegion(const VolumeSource& source, const StreamRegion& region,
                                       const StreamerOptions& options, VkDeviceSize gpuMemory);

 private:
  VolumeStreamer(Renderer& renderer, VolumeSource& source, const StreamerOptions& options);
  void want(const RegionPlan& plan);

  Renderer& renderer_;
  VolumeSource& source_;
  StreamerOptions options_;
  std::unique_ptr<ChunkCache> cache_;
  RegionPlan plan_;
  struct Wanted {
    BrickId id;
    int tier = 1;  // the cache's request tier
  };
  std::vector<Wanted> wanted_;  // in upload order: the coarsest level first
  StreamRegion region_;
  std::vector<ChunkKey> lastRequest_;
  std::optional<Error> failed_;
  bool reportedFailure_ = false;
  // Throughput: (time, bytesRead) samples of the last seconds.
  std::vector<std::pair<std::chrono::steady_clock::time_point, std::uint64_t>> rate_;
};

}  // namespace thinvol::gpu
