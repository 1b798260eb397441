#include "renderer/VolumeStreamer.hpp"

#include <algorithm>
#include <unordered_set>

#include "renderer/Renderer.hpp"
#include "scene/BrickBuilder.hpp"

namespace thinvol::gpu {

namespace {

using Clock = std::chrono::steady_clock;

// Slots beyond the two sets: room for a region that grows a little (an
// edit) without evicting what is wanted.
constexpr std::uint64_t kSpareSlots = 16;

BrickSet regionSet(const VolumeSource& source, const StreamRegion& region, int level, int b) {
  const SourceLevel& l = source.level(level);
  BrickSet set(l.dims, b);
  if (region.shell) set = shellBricks(*region.shell, region.params, l, b);
  if (region.box) set = set.united(boxBricks(*region.box, region.params, l, b));
  return set;
}

VkDeviceSize slotBytes(const VolumeSource& source, int b) {
  return VkDeviceSize(b + 2) * (b + 2) * (b + 2) * bytesPerVoxel(source.type());
}

}  // namespace

Result<RegionPlan> VolumeStreamer::planRegion(const VolumeSource& source,
                                              const StreamRegion& region,
                                              const StreamerOptions& options,
                                              VkDeviceSize gpuMemory) {
  const int b = options.brickSize;
  const int top = source.levelCount() - 1;
  const VkDeviceSize slot = slotBytes(source, b);
  std::uint64_t smallest = 0;
  for (int level = 0; level <= top; ++level) {
    RegionPlan plan;
    plan.drawnLevel = level;
    plan.coarsestLevel = std::min(top, level + PagedVolume::kMaxLevels - 1);
    plan.drawn = regionSet(source, region, level, b);
    if (plan.coarsestLevel > level) {
      const SourceLevel& c = source.level(plan.coarsestLevel);
      BrickSet all = BrickSet::all(c.dims, b);
      plan.coarse = all.size() * slot <= gpuMemory / 4
                        ? std::move(all)
                        : regionSet(source, region, plan.coarsestLevel, b);
    }
    const std::uint64_t slots = plan.drawn.size() + plan.coarse.size();
    if (slots * slot <= gpuMemory) {
      // Room for the region to grow (edits) where the limit allows.
      plan.poolBytes = std::min<VkDeviceSize>(gpuMemory, (2 * slots + kSpareSlots) * slot);
      return plan;
    }
    smallest = slots * slot;
  }
  return Error{ErrorCode::Unsupported, source.name(),
               "the view's bricks need " + std::to_string(smallest >> 20) +
                   " MiB of GPU memory even at the coarsest level, more than --gpu-memory " +
                   std::to_string(gpuMemory >> 20) + " MiB"};
}

VolumeStreamer::VolumeStreamer(Renderer& renderer, VolumeSource& source,
                               const StreamerOptions& options)
    : renderer_(renderer), source_(source), options_(options) {}

VolumeStreamer::~VolumeStreamer() = default;

Result<std::unique_ptr<VolumeStreamer>> VolumeStreamer::create(Renderer& renderer,
                                                               VolumeSource& source,
                                                               const StreamRegion& region,
                                                               const StreamerOptions& options) {
  const VkDeviceSize limit = options.gpuMemory > 0 ? options.gpuMemory : renderer.pagedMemoryLimit();
  auto plan = planRegion(source, region, options, limit);
  if (!plan) return plan.error();
  std::unique_ptr<VolumeStreamer> s(new VolumeStreamer(renderer, source, options));
  PagedVolumeDesc desc;
  for (int l = plan->drawnLevel; l <= plan->coarsestLevel; ++l) desc.levels.push_back(source.level(l));
  desc.type = source.type();
  desc.valueMin = options.valueMin;
  desc.valueMax = options.valueMax > options.valueMin ? options.valueMax : options.valueMin + 1.0;
  desc.brickSize = options.brickSize;
  desc.poolBytes = plan->poolBytes;
  // The streamer holds uploads to its own per-pump budget.
  desc.uploadBytesPerFrame = ~VkDeviceSize(0) >> 1;
  TV_TRY(renderer.setPagedVolume(desc));
  const std::uint64_t need = plan->drawn.size() + plan->coarse.size();
  if (renderer.pagedVolume()->stats().slotCount < need)
    return Error{ErrorCode::Unsupported, source.name(),
                 "the GPU pool's texture holds fewer slots than the view's bricks"};
  s->cache_ = std::make_unique<ChunkCache>(
      source, options.cacheBytes > 0 ? options.cacheBytes : defaultCacheBudget(),
      std::max(1, options.loaderThreads));
  s->want(*plan);
  s->plan_ = std::move(*plan);
  return s;
}

void VolumeStreamer::want(const RegionPlan& plan) {
  wanted_.clear();
  const int d = plan.drawnLevel;
  for (std::uint64_t k : plan.coarse.keys())
    wanted_.push_back({plan.coarsestLevel - d, plan.coarse.brick(k)});
  for (std::uint64_t k : plan.drawn.keys()) wanted_.push_back({0, plan.drawn.brick(k)});
  lastRequest_.clear();
}

Result<void> VolumeStreamer::setRegion(const StreamRegion& region) {
  StreamerOptions o = options_;
  auto plan = planRegion(source_, region, o, renderer_.pagedVolume()->desc().poolBytes);
  if (!plan) return plan.error();
  if (plan->drawnLevel != plan_.drawnLevel || plan->coarsestLevel != plan_.coarsestLevel)
    return Error{ErrorCode::Unsupported, source_.name(),
                 "the edited view's bricks do not fit the GPU pool at the level drawn"};
  want(*plan);
  plan_ = std::move(*plan);
  return {};
}

Result<bool> VolumeStreamer::pump() {
  if (failed_) {
    if (reportedFailure_) return false;
    reportedFailure_ = true;
    return *failed_;
  }
  if (auto e = cache_->loaderError()) {
    failed_ = e;
    reportedFailure_ = true;
    return *e;
  }
  (void)cache_->takeArrived();
  const PagedVolume& pv = *renderer_.pagedVolume();
  const int d = plan_.drawnLevel;
  const int coarsest = plan_.coarsestLevel - d;
  const VkDeviceSize slot = slotBytes(source_, options_.brickSize);
  const std::uint64_t window = std::max<std::uint64_t>(
      (options_.cacheBytes > 0 ? options_.cacheBytes : defaultCacheBudget()) / 2, 1);
  std::vector<BuiltBrick> built;
  std::vector<ChunkRequest> requests;
  std::unordered_set<ChunkKey, ChunkKeyHash> requested;
  std::uint64_t requestBytes = 0, builtBytes = 0;
  bool budgetLeft = true;
  for (const BrickId& id : wanted_) {
    if (pv.resident(id)) continue;
    const int level = id.level + d;
    if (budgetLeft) {
      if (auto b = BrickBuilder::fromCache(*cache_, level, options_.brickSize, id.brick)) {
        b->level = id.level;
        if (!b->uniform) builtBytes += slot;
        built.push_back(std::move(*b));
        // The coarsest level is never held to the budget (it is pinned).
        budgetLeft = id.level == coarsest || builtBytes < options_.uploadBytesPerPump;
        continue;
      }
    }
    if (requestBytes >= window) continue;
    const SourceLevel& l = source_.level(level);
    for (const ChunkKey& k :
         BrickBuilder::chunksOf(l, level, options_.brickSize, id.brick)) {
      if (!requested.insert(k).second) continue;
      requests.push_back({k, id.level == coarsest ? 0 : 1});
      requestBytes += l.chunkVoxels() * bytesPerVoxel(source_.type());
    }
  }
  // Renew the requests when they changed (chunks already resident are not
  // read again).
  std::vector<ChunkKey> keys;
  keys.reserve(requests.size());
  for (const ChunkRequest& r : requests) keys.push_back(r.key);
  if (keys != lastRequest_) {
    cache_->request(requests);
    lastRequest_ = std::move(keys);
  }
  if (built.empty()) return false;
  std::vector<BrickUpload> uploads;
  uploads.reserve(built.size());
  for (const BuiltBrick& b : built) uploads.push_back(uploadOf(b));
  auto r = renderer_.uploadBricks(uploads);
  if (!r) return r.error();
  return r->accepted > 0;
}

Result<bool> VolumeStreamer::waitComplete(
    double timeoutSeconds, const std::function<void(const StreamProgress&)>& onProgress) {
  const auto t0 = Clock::now();
  auto left = [&] {
    return timeoutSeconds < 0
               ? 1.0
               : timeoutSeconds - std::chrono::duration<double>(Clock::now() - t0).count();
  };
  for (;;) {
    auto changed = pump();
    if (!changed) return changed.error();
    StreamProgress p = progress();
    if (onProgress) onProgress(p);
    if (p.complete()) return true;
    if (left() <= 0.0) return false;
    // Nothing built: wait for the loaders (bounded, so the deadline holds).
    if (!*changed) cache_->waitArrived(std::min(0.05, std::max(left(), 0.0)));
  }
}

StreamProgress VolumeStreamer::progress() {
  StreamProgress p;
  p.drawnLevel = plan_.drawnLevel;
  const PagedVolume& pv = *renderer_.pagedVolume();
  const int coarsest = plan_.coarsestLevel - plan_.drawnLevel;
  for (const BrickId& id : wanted_) {
    const bool r = pv.resident(id);
    ++p.wanted;
    p.resident += r;
    if (id.level == coarsest) {
      ++p.coarseWanted;
      p.coarseResident += r;
    }
  }
  const ChunkCacheStats cs = cache_->stats();
  p.pendingChunks = cs.pending;
  p.bytesRead = cs.bytesRead;
  p.cacheBytes = cs.residentBytes;
  p.cacheHighWater = cs.highWaterBytes;
  p.poolBytes = pv.desc().poolBytes;
  const auto now = Clock::now();
  rate_.emplace_back(now, cs.bytesRead);
  while (rate_.size() > 2 && now - rate_.front().first > std::chrono::seconds(2)) rate_.erase(rate_.begin());
  const double dt = std::chrono::duration<double>(now - rate_.front().first).count();
  p.bytesPerSecond = dt > 0.05 ? double(cs.bytesRead - rate_.front().second) / dt : 0.0;
  return p;
}

}  // namespace thinvol::gpu
