#include "renderer/VolumeStreamer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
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

bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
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
  s->region_ = region;
  s->want(*plan);
  s->plan_ = std::move(*plan);
  return s;
}

void VolumeStreamer::want(const RegionPlan& plan) {
  wanted_.clear();
  const int d = plan.drawnLevel;
  for (std::uint64_t k : plan.coarse.keys())
    wanted_.push_back({{plan.coarsestLevel - d, plan.coarse.brick(k)}, 0});
  for (std::uint64_t k : plan.drawn.keys()) wanted_.push_back({{0, plan.drawn.brick(k)}, 1});
  lastRequest_.clear();
}

void VolumeStreamer::setViews(std::span<const Camera> views, bool classical) {
  if (!region_.shell || views.empty()) return;
  const Shell& shell = *region_.shell;
  const auto& P = classical ? shell.mesh.curved : shell.mesh.flat;
  const SourceLevel& l = source_.level(plan_.drawnLevel);
  const glm::dmat3 toIndex = glm::inverse(l.direction * glm::dmat3(glm::dvec3(l.spacing.x, 0, 0),
                                                                   glm::dvec3(0, l.spacing.y, 0),
                                                                   glm::dvec3(0, 0, l.spacing.z)));
  const double reach = shellReach(shell, region_.params);
  const int b = options_.brickSize;
  const BrickSet& drawn = plan_.drawn;
  std::unordered_map<std::uint64_t, int> tierOf;
  for (const Face& f : shell.mesh.faces) {
    // 0: in a view, 1: in a view widened to twice its size, 2: neither.
    int tier = 2;
    for (const Camera& c : views) {
      glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-lo);
      bool behind = false;
      for (int k = 0; k < 3; ++k) {
        const glm::dvec2 q = c.project(P[f[k]]);
        behind = behind || !std::isfinite(q.x) || !std::isfinite(q.y);
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
      }
      const glm::dvec2 size(c.width, c.height);
      if (behind) {
        tier = std::min(tier, 1);
      } else if (glm::all(glm::lessThanEqual(lo, size)) && glm::all(glm::greaterThanEqual(hi, glm::dvec2(0.0)))) {
        tier = 0;
      } else if (glm::all(glm::lessThanEqual(lo, 1.5 * size)) &&
                 glm::all(glm::greaterThanEqual(hi, -0.5 * size))) {
        tier = std::min(tier, 1);
      }
    }
    if (tier == 2) continue;
    // The bricks around the face's M_curv box, widened by the reach.
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3& x = shell.mesh.curved[f[k]];
      for (int c = 0; c < 8; ++c) {
        const glm::dvec3 corner = x + reach * glm::dvec3((c & 1) ? 1 : -1, (c & 2) ? 1 : -1,
                                                         (c & 4) ? 1 : -1);
        const glm::dvec3 i = toIndex * (corner - l.origin);
        lo = glm::min(lo, i);
        hi = glm::max(hi, i);
      }
    }
    if (!finite(lo) || !finite(hi)) continue;
    const glm::ivec3 b0 = glm::clamp(glm::ivec3(glm::floor((lo - 1.0) / double(b))), glm::ivec3(0),
                                     drawn.grid() - 1);
    const glm::ivec3 b1 = glm::clamp(glm::ivec3(glm::floor((hi + 1.0) / double(b))), glm::ivec3(0),
                                     drawn.grid() - 1);
    const glm::dvec3 span3(b1 - b0 + 1);
    if (span3.x * span3.y * span3.z > 4096.0) continue;  // a huge face: no priority
    for (int z = b0.z; z <= b1.z; ++z)
      for (int y = b0.y; y <= b1.y; ++y)
        for (int x = b0.x; x <= b1.x; ++x) {
          auto [it, added] = tierOf.emplace(drawn.key({x, y, z}), tier);
          if (!added) it->second = std::min(it->second, tier);
        }
  }
  const int coarsest = plan_.coarsestLevel - plan_.drawnLevel;
  for (Wanted& w : wanted_) {
    if (w.id.level == coarsest && coarsest != 0) continue;
    auto it = tierOf.find(drawn.key(w.id.brick));
    w.tier = it == tierOf.end() ? 2 : it->second;
  }
  // Coarsest first, then by tier; brick order within a tier.
  std::stable_sort(wanted_.begin(), wanted_.end(), [&](const Wanted& a, const Wanted& b2) {
    const int ta = a.id.level == coarsest && coarsest != 0 ? -1 : a.tier;
    const int tb = b2.id.level == coarsest && coarsest != 0 ? -1 : b2.tier;
    return ta < tb;
  });
  lastRequest_.clear();
}

Result<void> VolumeStreamer::setRegion(const StreamRegion& region) {
  StreamerOptions o = options_;
  auto plan = planRegion(source_, region, o, renderer_.pagedVolume()->desc().poolBytes);
  if (!plan) return plan.error();
  if (plan->drawnLevel != plan_.drawnLevel || plan->coarsestLevel != plan_.coarsestLevel)
    return Error{ErrorCode::Unsupported, source_.name(),
                 "the edited view's bricks do not fit the GPU pool at the level drawn"};
  region_ = region;
  want(*plan);
  plan_ = std::move(*plan);
  return {};
}

Result<bool> VolumeStreamer::pump(double budgetScale) {
  budgetScale = std::max(budgetScale, 1e-6);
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
  const auto start = Clock::now();
  auto overTime = [&] {
    return options_.buildSecondsPerPump > 0.0 &&
           std::chrono::duration<double>(Clock::now() - start).count() >
               options_.buildSecondsPerPump * budgetScale;
  };
  for (const Wanted& w : wanted_) {
    const BrickId& id = w.id;
    if (pv.resident(id)) continue;
    const int level = id.level + d;
    if (budgetLeft) {
      if (auto b = BrickBuilder::fromCache(*cache_, level, options_.brickSize, id.brick)) {
        b->level = id.level;
        if (!b->uniform) builtBytes += slot;
        built.push_back(std::move(*b));
        // The coarsest level is never held to the budget (it is pinned).
        budgetLeft = id.level == coarsest ||
                     (double(builtBytes) < double(options_.uploadBytesPerPump) * budgetScale &&
                      !overTime());
        continue;
      }
    }
    if (requestBytes >= window) continue;
    const SourceLevel& l = source_.level(level);
    for (const ChunkKey& k :
         BrickBuilder::chunksOf(l, level, options_.brickSize, id.brick)) {
      if (!requested.insert(k).second) continue;
      requests.push_back({k, w.tier});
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
  for (const Wanted& w : wanted_) {
    const BrickId& id = w.id;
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
