// ChunkCache: the host RAM cache between a VolumeSource and its users (the
// GPU brick pool, the CPU renderer, convert): decoded chunks kept in LRU
// order within a byte budget, read by background loader threads in priority
// order. A chunk whose voxels are all one value (absent chunks = fill) is
// kept as that value alone, so sparse scans cost nothing for their air.
//
// Two ways in: get() reads what is missing and waits (batch renders, tests);
// request() replaces the set of wanted chunks and returns at once — loader
// threads read them, best tier first, and drop requests that left the set;
// takeArrived() hands out what came in since (interactive front ends refine
// then, and only then).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <unordered_map>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Result.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol {

struct ChunkKey {
  int level = 0;
  glm::ivec3 chunk{0};
  bool operator==(const ChunkKey& o) const { return level == o.level && chunk == o.chunk; }
  std::uint64_t hash() const {
    return (std::uint64_t(level) << 58) ^ (std::uint64_t(std::uint32_t(chunk.z)) << 38) ^
           (std::uint64_t(std::uint32_t(chunk.y)) << 19) ^ std::uint64_t(std::uint32_t(chunk.x));
  }
};

struct ChunkKeyHash {
  std::size_t operator()(const ChunkKey& k) const { return std::size_t(k.hash()); }
};

// A decoded chunk: its voxels (the level's full chunk shape, x fastest), or
// only `value` when every voxel equals it (uniform).
struct CachedChunk {
  bool uniform = false;
  double value = 0.0;                     // the voxels' value when uniform
  double minValue = 0.0, maxValue = 0.0;  // over the voxels inside the level's dims
  std::vector<std::byte> bytes;           // empty when uniform
  std::size_t byteSize() const { return bytes.size() + sizeof(CachedChunk); }
};

struct ChunkRequest {
  ChunkKey key;
  int tier = 0;  // 0 first: in the current views; 1 near them; 2 the rest
};

struct ChunkCacheStats {
  std::uint64_t residentBytes = 0, residentChunks = 0;
  std::uint64_t hits = 0, misses = 0;  // get()/find() lookups
  std::uint64_t chunksRead = 0;        // readChunks results taken in
  std::uint64_t bytesRead = 0;         // their decoded bytes (chunks with data)
  std::uint64_t evictions = 0;
  std::uint64_t pending = 0;    // requested, not yet read
  std::uint64_t cancelled = 0;  // requests dropped before reading
  std::uint64_t highWaterBytes = 0;
};

class ChunkCache {
 public:
  // budgetBytes: resident decoded bytes kept; loaderThreads 0 = no
  // background loading (request() then does nothing until get()).
  ChunkCache(VolumeSource& source, std::uint64_t budgetBytes, int loaderThreads = 2);
  ~ChunkCache();
  ChunkCache(const ChunkCache&) = delete;
  ChunkCache& operator=(const ChunkCache&) = delete;

  VolumeSource& source() { return source_; }

  // The chunk if resident (and marks it recently used), else nullptr; no I/O.
  std::shared_ptr<const CachedChunk> find(const ChunkKey& key);

  // Every chunk of keys, reading the missing ones (in batches, in parallel
  // where the source can) and waiting for them. Results in key order. A
  // returned chunk stays valid while held even if evicted.
  Result<std::vector<std::shared_ptr<const CachedChunk>>> get(std::span<const ChunkKey> keys);

  // Replaces the wanted set: chunks not resident are read by the loader
  // threads, lower tier first; pending requests not in the new set are
  // cancelled. Returns at once.
  void request(std::span<const ChunkRequest> wanted);
  // Keys that became resident through request() since the last call.
  std::vector<ChunkKey> takeArrived();
  // The first error a loader met (then it stops loading), if any.
  std::optional<Error> loaderError();
  // Blocks until nothing is pending (tests, batch renders with a deadline:
  // returns false when the timeout passed first).
  bool waitIdle(double timeoutSeconds);
  // Blocks until takeArrived() has something, a loader failed or nothing is
  // pending, at most timeoutSeconds; true unless the timeout passed first.
  bool waitArrived(double timeoutSeconds);

  ChunkCacheStats stats();

  // The CachedChunk of a decoded chunk (uniform detection, min/max).
  static CachedChunk summarize(const VolumeSource& source, int level, glm::ivec3 chunk,
                               ChunkData data);

 private:
  struct Entry {
    std::shared_ptr<const CachedChunk> chunk;
    std::list<ChunkKey>::iterator lru;
  };

  VolumeSource& source_;
  std::uint64_t budget_;
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::unordered_map<ChunkKey, Entry, ChunkKeyHash> entries_;
  std::list<ChunkKey> lru_;  // front = most recent
  // Pending requests by tier (each a FIFO), and the wanted set's tiers.
  std::vector<std::deque<ChunkKey>> queue_;
  std::unordered_map<ChunkKey, int, ChunkKeyHash> wanted_;
  std::unordered_map<ChunkKey, bool, ChunkKeyHash> inFlight_;
  std::vector<ChunkKey> arrived_;
  std::optional<Error> loaderError_;
  ChunkCacheStats stats_;
  bool stop_ = false;
  std::vector<std::thread> loaders_;

  void insertLocked(const ChunkKey& key, std::shared_ptr<const CachedChunk> chunk);
  void loaderLoop();
  std::vector<ChunkKey> takeBatchLocked();
};

// Default host cache budget: a quarter of physical memory.
std::uint64_t defaultCacheBudget();

}  // namespace thinvol
