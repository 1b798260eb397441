// Helpers of the paged-volume tests: an in-memory multiresolution source
// (2x2x2 averages, NGFF placement: a coarse voxel's centre is the mean of
// its fine ones'), the PagedVolumeDesc of a source, and uploads of built
// bricks until the renderer has taken them all.
#pragma once

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <cstring>
#include <memory>
#include <mutex>
#include <vector>

#include "renderer/Renderer.hpp"
#include "scene/BrickBuilder.hpp"
#include "scene/ChunkCache.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol::test {

// The 2x2x2 mean of v (clamped at odd edges), rounded to v's type.
inline Volume halve(const Volume& v) {
  const glm::ivec3 d = v.dims(), h = (d + 1) / 2;
  Volume out(h, v.type());
  for (int k = 0; k < h.z; ++k)
    for (int j = 0; j < h.y; ++j)
      for (int i = 0; i < h.x; ++i) {
        double s = 0.0;
        for (int c = 0; c < 8; ++c) {
          const glm::ivec3 p =
              glm::min(2 * glm::ivec3(i, j, k) + glm::ivec3(c & 1, (c >> 1) & 1, c >> 2), d - 1);
          s += v.voxel(p.x, p.y, p.z);
        }
        out.setVoxel(i, j, k, s / 8.0);
      }
  out.setSpacing(2.0 * v.spacing());
  out.setDirection(v.direction());
  out.setOrigin(v.indexToPhysical(glm::dvec3(0.5)));
  out.updateStatistics();
  return out;
}

// The levels of `finest` (2x2x2 means) in memory, each one chunk, or
// chunks of `chunk` voxels a side (> 0). A gate, when closed, holds every
// read of level 0 until it opens (a slow store).
class PyramidSource final : public VolumeSource {
 public:
  PyramidSource(const Volume& finest, int levels, int chunk = 0) {
    name_ = "pyramid";
    format_ = "in memory";
    type_ = finest.type();
    volumes_.push_back(finest);
    for (int l = 1; l < levels; ++l) volumes_.push_back(halve(volumes_.back()));
    for (const Volume& v : volumes_) {
      SourceLevel s;
      s.dims = v.dims();
      s.chunk = chunk > 0 ? glm::min(glm::ivec3(chunk), v.dims()) : v.dims();
      s.spacing = v.spacing();
      s.origin = v.origin();
      s.direction = v.direction();
      levels_.push_back(s);
    }
  }
  std::vector<Result<ChunkData>> readChunks(int level,
                                            std::span<const glm::ivec3> chunks) override {
    {
      std::lock_guard lock(gateMutex_);
      for (glm::ivec3 c : chunks) order_.push_back({level, c});
      calls_.push_back(chunks.size());
    }
    if (level == 0) {
      std::unique_lock lock(gateMutex_);
      gateCv_.wait(lock, [&] { return open_; });
    }
    const Volume& v = volumes_[std::size_t(level)];
    const SourceLevel& l = levels_[std::size_t(level)];
    const std::size_t vb = bytesPerVoxel(type_);
    std::vector<Result<ChunkData>> out;
    for (glm::ivec3 c : chunks) {
      reads_ += 1;
      std::vector<std::byte> data(l.chunkVoxels() * vb);
      const glm::ivec3 lo = c * l.chunk, hi = glm::min(lo + l.chunk, l.dims);
      for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y)
          std::memcpy(data.data() + ((std::size_t(z - lo.z) * l.chunk.y + (y - lo.y)) * l.chunk.x) * vb,
                      v.bytes().data() + v.linearIndex(lo.x, y, z) * vb,
                      std::size_t(hi.x - lo.x) * vb);
      out.emplace_back(ChunkData(std::move(data)));
    }
    return out;
  }
  const Volume& volume(int level) const { return volumes_[std::size_t(level)]; }
  void setGate(bool open) {
    {
      std::lock_guard lock(gateMutex_);
      open_ = open;
    }
    gateCv_.notify_all();
  }
  std::uint64_t reads() const { return reads_; }
  // The chunks asked for, in the order of the calls, and each call's count.
  std::vector<ChunkKey> order() {
    std::lock_guard lock(gateMutex_);
    return order_;
  }
  std::vector<std::size_t> calls() {
    std::lock_guard lock(gateMutex_);
    return calls_;
  }

 private:
  std::vector<Volume> volumes_;
  std::mutex gateMutex_;
  std::condition_variable gateCv_;
  bool open_ = true;
  std::vector<ChunkKey> order_;
  std::vector<std::size_t> calls_;
  std::atomic<std::uint64_t> reads_{0};
};

inline gpu::PagedVolumeDesc pagedDesc(const VolumeSource& src, int brickSize,
                                      VkDeviceSize poolBytes, VkDeviceSize budget) {
  gpu::PagedVolumeDesc d;
  for (int l = 0; l < src.levelCount(); ++l) d.levels.push_back(src.level(l));
  d.type = src.type();
  d.brickSize = brickSize;
  d.poolBytes = poolBytes;
  d.uploadBytesPerFrame = budget;
  return d;
}

inline std::vector<gpu::BrickUpload> uploadsOf(const std::vector<BuiltBrick>& bricks) {
  std::vector<gpu::BrickUpload> u;
  for (const BuiltBrick& b : bricks) u.push_back(gpu::uploadOf(b));
  return u;
}

// Uploads every brick (one call: the budget must hold them).
inline void uploadAll(gpu::Renderer& r, const std::vector<BuiltBrick>& bricks) {
  auto u = uploadsOf(bricks);
  auto res = r.uploadBricks(u);
  ASSERT_TRUE(res.ok()) << res.error().message();
  ASSERT_EQ(res->accepted, u.size());
}

}  // namespace thinvol::test
