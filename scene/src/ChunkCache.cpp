// The host chunk cache: LRU within a byte budget, loader threads by tier.
#include "scene/ChunkCache.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_set>

namespace thinvol {
namespace {

// Chunks read per readChunks call: large enough for an HTTP source to keep
// many requests in flight, small enough to drop stale work soon.
constexpr std::size_t kBatch = 32;

template <class T>
void scan(const std::byte* bytes, const SourceLevel& l, glm::ivec3 chunk, CachedChunk& out) {
  const glm::ivec3 inside = glm::min(l.chunk, l.dims - chunk * l.chunk);
  const T* v = reinterpret_cast<const T*>(bytes);
  const T first = v[0];
  bool uniform = true;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int z = 0; z < inside.z; ++z)
    for (int y = 0; y < inside.y; ++y) {
      const T* row = v + (std::size_t(z) * l.chunk.y + y) * l.chunk.x;
      for (int x = 0; x < inside.x; ++x) {
        const T s = row[x];
        if (std::memcmp(&s, &first, sizeof(T)) != 0) uniform = false;
        const double d = double(s);
        if (d < lo) lo = d;  // NaN compares false: ignored
        if (d > hi) hi = d;
      }
    }
  out.uniform = uniform;
  out.value = double(first);
  out.minValue = lo <= hi ? lo : double(first);
  out.maxValue = lo <= hi ? hi : double(first);
}

}  // namespace

std::uint64_t defaultCacheBudget() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || pageSize <= 0) return std::uint64_t(4) << 30;
  return std::uint64_t(pages) * std::uint64_t(pageSize) / 4;
}

CachedChunk ChunkCache::summarize(const VolumeSource& source, int level, glm::ivec3 chunk,
                                  ChunkData data) {
  CachedChunk c;
  if (!data) {
    c.uniform = true;
    c.value = c.minValue = c.maxValue = source.fillValue();
    return c;
  }
  const SourceLevel& l = source.level(level);
  switch (source.type()) {
    case VoxelType::U8:
      scan<std::uint8_t>(data->data(), l, chunk, c);
      break;
    case VoxelType::U16:
      scan<std::uint16_t>(data->data(), l, chunk, c);
      break;
    case VoxelType::I16:
      scan<std::int16_t>(data->data(), l, chunk, c);
      break;
    case VoxelType::F32:
      scan<float>(data->data(), l, chunk, c);
      break;
  }
  if (!c.uniform) c.bytes = std::move(*data);
  return c;
}

ChunkCache::ChunkCache(VolumeSource& source, std::uint64_t budgetBytes, int loaderThreads)
    : source_(source), budget_(budgetBytes), queue_(3) {
  for (int i = 0; i < loaderThreads; ++i) loaders_.emplace_back([this] { loaderLoop(); });
}

ChunkCache::~ChunkCache() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : loaders_) t.join();
}

std::shared_ptr<const CachedChunk> ChunkCache::find(const ChunkKey& key) {
  std::lock_guard lock(mutex_);
  auto it = entries_.find(key);
  if (it == entries_.end()) {
    ++stats_.misses;
    return nullptr;
  }
  ++stats_.hits;
  lru_.splice(lru_.begin(), lru_, it->second.lru);
  return it->second.chunk;
}

void ChunkCache::insertLocked(const ChunkKey& key, std::shared_ptr<const CachedChunk> chunk) {
  ++stats_.chunksRead;
  auto it = entries_.find(key);
  if (it != entries_.end()) {  // read twice (get() beside a loader): keep one
    lru_.splice(lru_.begin(), lru_, it->second.lru);
    return;
  }
  lru_.push_front(key);
  stats_.residentBytes += chunk->byteSize();
  entries_.emplace(key, Entry{std::move(chunk), lru_.begin()});
  while (stats_.residentBytes > budget_ && lru_.size() > 1) {
    const ChunkKey victim = lru_.back();
    auto v = entries_.find(victim);
    stats_.residentBytes -= v->second.chunk->byteSize();
    entries_.erase(v);
    lru_.pop_back();
    ++stats_.evictions;
  }
  stats_.residentChunks = entries_.size();
  stats_.highWaterBytes = std::max(stats_.highWaterBytes, stats_.residentBytes);
}

Result<std::vector<std::shared_ptr<const CachedChunk>>> ChunkCache::get(
    std::span<const ChunkKey> keys) {
  std::vector<std::shared_ptr<const CachedChunk>> out(keys.size());
  std::vector<std::size_t> missing;
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (!(out[i] = find(keys[i]))) missing.push_back(i);
  // Read level by level, kBatch at a time.
  std::stable_sort(missing.begin(), missing.end(),
                   [&](std::size_t a, std::size_t b) { return keys[a].level < keys[b].level; });
  for (std::size_t start = 0; start < missing.size();) {
    const int level = keys[missing[start]].level;
    std::size_t end = start;
    std::vector<glm::ivec3> chunks;
    while (end < missing.size() && keys[missing[end]].level == level && chunks.size() < kBatch)
      chunks.push_back(keys[missing[end++]].chunk);
    auto results = source_.readChunks(level, chunks);
    for (std::size_t r = 0; r < chunks.size(); ++r) {
      if (!results[r].ok()) return results[r].error();
      const std::uint64_t bytes = results[r]->has_value() ? (*results[r])->size() : 0;
      auto chunk = std::make_shared<const CachedChunk>(
          summarize(source_, level, chunks[r], std::move(results[r]).value()));
      out[missing[start + r]] = chunk;
      std::lock_guard lock(mutex_);
      stats_.bytesRead += bytes;
      insertLocked(keys[missing[start + r]], std::move(chunk));
    }
    start = end;
  }
  return out;
}

void ChunkCache::request(std::span<const ChunkRequest> wanted) {
  {
    std::lock_guard lock(mutex_);
    std::unordered_map<ChunkKey, int, ChunkKeyHash> next;
    next.reserve(wanted.size());
    for (const ChunkRequest& r : wanted) {
      auto [it, added] = next.emplace(r.key, std::clamp(r.tier, 0, 2));
      if (!added) it->second = std::min(it->second, std::clamp(r.tier, 0, 2));
    }
    for (auto& tier : queue_)
      for (const ChunkKey& k : tier)
        if (!next.count(k)) ++stats_.cancelled;
    for (auto& tier : queue_) tier.clear();
    std::unordered_set<ChunkKey, ChunkKeyHash> queued;
    for (const ChunkRequest& r : wanted) {
      if (entries_.count(r.key) || inFlight_.count(r.key) || !queued.insert(r.key).second) continue;
      queue_[std::size_t(next[r.key])].push_back(r.key);
    }
    wanted_ = std::move(next);
    stats_.pending = queue_[0].size() + queue_[1].size() + queue_[2].size() + inFlight_.size();
  }
  wake_.notify_all();
}

std::vector<ChunkKey> ChunkCache::takeBatchLocked() {
  // The front of the best non-empty tier, as long as it stays on one level.
  std::vector<ChunkKey> batch;
  for (auto& tier : queue_) {
    if (tier.empty()) continue;
    const int level = tier.front().level;
    while (!tier.empty() && tier.front().level == level && batch.size() < kBatch) {
      batch.push_back(tier.front());
      tier.pop_front();
    }
    break;
  }
  return batch;
}

void ChunkCache::loaderLoop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] {
      return stop_ || (!loaderError_ && std::any_of(queue_.begin(), queue_.end(),
                                                    [](const auto& t) { return !t.empty(); }));
    });
    if (stop_) return;
    std::vector<ChunkKey> batch = takeBatchLocked();
    for (const ChunkKey& k : batch) inFlight_[k] = true;
    const int level = batch.front().level;
    std::vector<glm::ivec3> chunks;
    for (const ChunkKey& k : batch) chunks.push_back(k.chunk);
    lock.unlock();
    auto results = source_.readChunks(level, chunks);
    std::vector<std::shared_ptr<const CachedChunk>> decoded(batch.size());
    std::optional<Error> error;
    std::uint64_t bytes = 0;
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (!results[i].ok()) {
        if (!error) error = results[i].error();
        continue;
      }
      if (results[i]->has_value()) bytes += (*results[i])->size();
      decoded[i] = std::make_shared<const CachedChunk>(
          summarize(source_, level, chunks[i], std::move(results[i]).value()));
    }
    lock.lock();
    stats_.bytesRead += bytes;
    for (std::size_t i = 0; i < batch.size(); ++i) {
      inFlight_.erase(batch[i]);
      if (!decoded[i]) continue;
      insertLocked(batch[i], std::move(decoded[i]));
      if (wanted_.count(batch[i])) arrived_.push_back(batch[i]);
    }
    if (error && !loaderError_) loaderError_ = error;
    stats_.pending = queue_[0].size() + queue_[1].size() + queue_[2].size() + inFlight_.size();
    idle_.notify_all();
  }
}

std::vector<ChunkKey> ChunkCache::takeArrived() {
  std::lock_guard lock(mutex_);
  return std::exchange(arrived_, {});
}

std::optional<Error> ChunkCache::loaderError() {
  std::lock_guard lock(mutex_);
  return loaderError_;
}

bool ChunkCache::waitIdle(double timeoutSeconds) {
  std::unique_lock lock(mutex_);
  return idle_.wait_for(lock, std::chrono::duration<double>(timeoutSeconds), [&] {
    return loaderError_ ||
           (inFlight_.empty() &&
            std::all_of(queue_.begin(), queue_.end(), [](const auto& t) { return t.empty(); }));
  });
}

bool ChunkCache::waitArrived(double timeoutSeconds) {
  std::unique_lock lock(mutex_);
  return idle_.wait_for(lock, std::chrono::duration<double>(timeoutSeconds), [&] {
    return loaderError_ || !arrived_.empty() ||
           (inFlight_.empty() &&
            std::all_of(queue_.begin(), queue_.end(), [](const auto& t) { return t.empty(); }));
  });
}

ChunkCacheStats ChunkCache::stats() {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace thinvol
