// BrickSet: a sorted set of brick keys over a level's brick grid, the
// result of the residency computations (Residency.cpp).
#include <algorithm>
#include <iterator>
#include <utility>
#include <vector>

#include "scene/Check.hpp"
#include "scene/Residency.hpp"

namespace thinvol {

BrickSet::BrickSet(glm::ivec3 dims, int brickSize) : dims_(dims), brickSize_(brickSize) {
  CHECK(brickSize > 0 && dims.x > 0 && dims.y > 0 && dims.z > 0);
  grid_ = (dims + brickSize - 1) / brickSize;
}

BrickSet BrickSet::all(glm::ivec3 dims, int brickSize) {
  BrickSet s(dims, brickSize);
  s.keys_.resize(s.totalBricks());
  for (std::uint64_t k = 0; k < s.keys_.size(); ++k) s.keys_[k] = k;
  return s;
}

BrickSet BrickSet::fromKeys(glm::ivec3 dims, int brickSize, std::vector<std::uint64_t> keys) {
  BrickSet s(dims, brickSize);
  if (!std::is_sorted(keys.begin(), keys.end())) std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  CHECK(keys.empty() || keys.back() < s.totalBricks());
  s.keys_ = std::move(keys);
  return s;
}

glm::ivec3 BrickSet::brick(std::uint64_t key) const {
  const std::uint64_t gx = std::uint64_t(grid_.x), gy = std::uint64_t(grid_.y);
  return glm::ivec3(int(key % gx), int((key / gx) % gy), int(key / (gx * gy)));
}

bool BrickSet::contains(glm::ivec3 b) const {
  if (glm::any(glm::lessThan(b, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(b, grid_)))
    return false;
  return std::binary_search(keys_.begin(), keys_.end(), key(b));
}

std::vector<std::uint8_t> BrickSet::mask() const {
  std::vector<std::uint8_t> m(totalBricks(), 0);
  for (std::uint64_t k : keys_) m[k] = 1;
  return m;
}

BrickSet BrickSet::united(const BrickSet& other) const {
  CHECK(dims_ == other.dims_ && brickSize_ == other.brickSize_);
  BrickSet s(dims_, brickSize_);
  std::set_union(keys_.begin(), keys_.end(), other.keys_.begin(), other.keys_.end(),
                 std::back_inserter(s.keys_));
  return s;
}

bool BrickSet::includes(const BrickSet& other) const {
  CHECK(dims_ == other.dims_ && brickSize_ == other.brickSize_);
  return std::includes(keys_.begin(), keys_.end(), other.keys_.begin(), other.keys_.end());
}

ResidencyStats BrickSet::stats(std::size_t bytesPerVoxel) const {
  ResidencyStats st;
  st.bricks = keys_.size();
  st.totalBricks = totalBricks();
  st.fraction = st.totalBricks ? double(st.bricks) / double(st.totalBricks) : 0.0;
  for (std::uint64_t k : keys_) {
    glm::ivec3 b = brick(k), n = voxelHi(b) - voxelLo(b);
    st.voxels += std::uint64_t(n.x) * std::uint64_t(n.y) * std::uint64_t(n.z);
  }
  const std::uint64_t full = std::uint64_t(brickSize_) * brickSize_ * brickSize_;
  st.bytes = st.bricks * full * bytesPerVoxel;
  return st;
}

}  // namespace thinvol
