// The host chunk cache: contents equal the source's, the budget holds (LRU),
// uniform chunks cost no voxel bytes, loaders read by tier and drop what
// left the wanted set.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <mutex>
#include <thread>

#include "scene/ChunkCache.hpp"
#include "scene/VolumeSource.hpp"

using namespace thinvol;

namespace {

// A source that counts and records its reads, optionally slowly.
class CountingSource final : public VolumeSource {
 public:
  CountingSource(std::unique_ptr<VolumeSource> inner, int delayMs = 0)
      : inner_(std::move(inner)), delayMs_(delayMs) {
    name_ = "counting";
    format_ = "test";
    type_ = inner_->type();
    fill_ = inner_->fillValue();
    for (int l = 0; l < inner_->levelCount(); ++l) levels_.push_back(inner_->level(l));
  }
  std::vector<Result<ChunkData>> readChunks(int level,
                                            std::span<const glm::ivec3> chunks) override {
    if (delayMs_) std::this_thread::sleep_for(std::chrono::milliseconds(delayMs_));
    {
      std::lock_guard lock(mutex);
      ++calls;
      for (glm::ivec3 c : chunks) order.push_back(c);
    }
    return inner_->readChunks(level, chunks);
  }
  std::mutex mutex;
  int calls = 0;
  std::vector<glm::ivec3> order;

 private:
  std::unique_ptr<VolumeSource> inner_;
  int delayMs_;
};

Volume testVolume() {
  Volume v(glm::ivec3(40, 24, 16), VoxelType::U16);
  for (int z = 0; z < 16; ++z)
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 40; ++x)
        v.setVoxel(x, y, z,
                   x < 8 ? 5.0 : double(x * 31 + y * 7 + z * 1000));  // x < 8: uniform chunks
  return v;
}

std::size_t chunkBytes() {
  return 8 * 8 * 8 * 2;
}

TEST(ChunkCache, GetEqualsTheSourceAndHitsTheSecondTime) {
  CountingSource src(makeMemorySource(testVolume(), glm::ivec3(8)));
  ChunkCache cache(src, 1u << 20, 0);
  std::vector<ChunkKey> keys;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 5; ++x) keys.push_back({0, {x, y, z}});
  auto got = cache.get(keys);
  ASSERT_TRUE(got.ok());
  const Volume v = testVolume();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const CachedChunk& c = *got.value()[i];
    const glm::ivec3 o = keys[i].chunk * 8;
    EXPECT_EQ(c.uniform, keys[i].chunk.x == 0) << i;
    double lo = 1e300, hi = -1e300;
    for (int z = 0; z < 8; ++z)
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
          const double expect = v.voxel(o.x + x, o.y + y, o.z + z);
          lo = std::min(lo, expect);
          hi = std::max(hi, expect);
          if (c.uniform) {
            ASSERT_EQ(c.value, expect);
          } else {
            std::uint16_t got16;
            std::memcpy(&got16, c.bytes.data() + ((z * 8 + y) * 8 + x) * 2, 2);
            ASSERT_EQ(double(got16), expect);
          }
        }
    EXPECT_EQ(c.minValue, lo);
    EXPECT_EQ(c.maxValue, hi);
    if (c.uniform) {
      EXPECT_TRUE(c.bytes.empty());
    }
  }
  const int calls = src.calls;
  auto again = cache.get(keys);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(src.calls, calls);  // all hits
  EXPECT_EQ(cache.stats().hits, keys.size());
}

TEST(ChunkCache, BudgetEvictsLeastRecentlyUsed) {
  CountingSource src(makeMemorySource(testVolume(), glm::ivec3(8)));
  const std::uint64_t budget = 3 * (chunkBytes() + sizeof(CachedChunk));
  ChunkCache cache(src, budget, 0);
  const ChunkKey a{0, {1, 0, 0}}, b{0, {2, 0, 0}}, c{0, {3, 0, 0}}, d{0, {4, 0, 0}};
  for (const ChunkKey& k : {a, b, c}) ASSERT_TRUE(cache.get(std::span(&k, 1)).ok());
  ASSERT_NE(cache.find(a), nullptr);  // a is now the most recent: b is the oldest
  ASSERT_TRUE(cache.get(std::span(&d, 1)).ok());
  EXPECT_LE(cache.stats().residentBytes, budget);
  EXPECT_EQ(cache.find(b), nullptr);
  EXPECT_NE(cache.find(a), nullptr);
  EXPECT_NE(cache.find(c), nullptr);
  EXPECT_NE(cache.find(d), nullptr);
  EXPECT_EQ(cache.stats().evictions, 1u);
  // 200 more reads never exceed the budget.
  for (int i = 0; i < 200; ++i) {
    const ChunkKey k{0, {1 + i % 4, (i / 4) % 3, (i / 12) % 2}};
    ASSERT_TRUE(cache.get(std::span(&k, 1)).ok());
    ASSERT_LE(cache.stats().residentBytes, budget);
  }
  EXPECT_LE(cache.stats().highWaterBytes, budget);
}

TEST(ChunkCache, LoadersReadTheBestTierFirstAndDropCancelledRequests) {
  CountingSource src(makeMemorySource(testVolume(), glm::ivec3(8)), /*delayMs=*/30);
  ChunkCache cache(src, 1u << 20, 1);
  // Tier 2 listed first: the loader must still start with tier 0.
  std::vector<ChunkRequest> wanted;
  for (int x = 0; x < 5; ++x) wanted.push_back({{0, {x, 2, 1}}, 2});
  wanted.push_back({{0, {3, 1, 0}}, 0});
  cache.request(wanted);
  ASSERT_TRUE(cache.waitIdle(10));
  ASSERT_FALSE(src.order.empty());
  EXPECT_EQ(src.order.front(), glm::ivec3(3, 1, 0));
  auto arrived = cache.takeArrived();
  EXPECT_EQ(arrived.size(), wanted.size());
  EXPECT_TRUE(cache.takeArrived().empty());
}

TEST(ChunkCache, ReplacedRequestsAreCancelled) {
  // 4^3 chunks: 240 of them, more than one loader batch.
  CountingSource src(makeMemorySource(testVolume(), glm::ivec3(4)), /*delayMs=*/30);
  ChunkCache cache(src, 8u << 20, 1);
  std::vector<ChunkRequest> big;
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 10; ++x) big.push_back({{0, {x, y, z}}, 1});
  cache.request(big);
  const ChunkRequest small{{0, {9, 5, 3}}, 0};
  cache.request(std::span(&small, 1));
  ASSERT_TRUE(cache.waitIdle(10));
  EXPECT_NE(cache.find(small.key), nullptr);
  EXPECT_GT(cache.stats().cancelled, 100u);
  EXPECT_LE(src.order.size(), 2 * 32u + 1);  // at most the batches already started
}

}  // namespace
