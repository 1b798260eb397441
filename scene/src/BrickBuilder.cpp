#include "scene/BrickBuilder.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "scene/Check.hpp"

namespace thinvol {

namespace {

double loadValue(VoxelType type, const std::byte* p) {
  switch (type) {
    case VoxelType::U8:
      return double(std::uint8_t(*p));
    case VoxelType::I16: {
      std::int16_t v;
      std::memcpy(&v, p, sizeof(v));
      return double(v);
    }
    case VoxelType::U16: {
      std::uint16_t v;
      std::memcpy(&v, p, sizeof(v));
      return double(v);
    }
    case VoxelType::F32: {
      float v;
      std::memcpy(&v, p, sizeof(v));
      return double(v);
    }
  }
  return 0.0;
}

}  // namespace

BrickBuilder::BrickBuilder(VolumeSource& source, int brickSize)
    : source_(source), brickSize_(brickSize) {
  CHECK(brickSize >= 1);
}

glm::ivec3 BrickBuilder::grid(int level) const {
  return (source_.level(level).dims + brickSize_ - 1) / brickSize_;
}

BuiltBrick BrickBuilder::fromBox(VoxelType type, glm::ivec3 dims, int brickSize, glm::ivec3 brick,
                                 glm::ivec3 lo, glm::ivec3 size,
                                 std::span<const std::byte> voxels) {
  const std::size_t vb = bytesPerVoxel(type);
  CHECK(voxels.size() == std::size_t(size.x) * size.y * size.z * vb);
  const int S = brickSize + 2;
  const glm::ivec3 first = brick * brickSize - 1;  // the slot's voxel 0 in the level
  BuiltBrick out;
  out.brick = brick;
  out.voxels.resize(std::size_t(S) * S * S * vb);
  // Per axis, the box voxel each slot voxel repeats (the clamp to the edge).
  std::array<std::vector<int>, 3> from;
  for (int a = 0; a < 3; ++a) {
    from[std::size_t(a)].resize(std::size_t(S));
    for (int i = 0; i < S; ++i) {
      const int g = std::clamp(first[a] + i, 0, dims[a] - 1) - lo[a];
      CHECK(g >= 0 && g < size[a]);
      from[std::size_t(a)][std::size_t(i)] = g;
    }
  }
  std::byte* dst = out.voxels.data();
  for (int z = 0; z < S; ++z)
    for (int y = 0; y < S; ++y) {
      const std::size_t row =
          (std::size_t(from[2][std::size_t(z)]) * size.y + std::size_t(from[1][std::size_t(y)])) *
          std::size_t(size.x);
      for (int x = 0; x < S; ++x, dst += vb)
        std::memcpy(dst, voxels.data() + (row + std::size_t(from[0][std::size_t(x)])) * vb, vb);
    }
  // Uniform: every voxel's bytes equal the first's (and it is a number).
  const std::byte* v = out.voxels.data();
  bool uniform = true;
  for (std::size_t i = vb; uniform && i < out.voxels.size(); i += vb)
    uniform = std::memcmp(v, v + i, vb) == 0;
  double lo2 = std::numeric_limits<double>::infinity(), hi2 = -lo2;
  for (std::size_t i = 0; i < out.voxels.size(); i += vb) {
    const double x = loadValue(type, v + i);
    if (std::isfinite(x)) {
      lo2 = std::min(lo2, x);
      hi2 = std::max(hi2, x);
      if (uniform) break;
    }
  }
  out.minValue = lo2;
  out.maxValue = hi2;
  if (uniform && lo2 <= hi2) {
    out.uniform = true;
    out.value = lo2;
    out.voxels.clear();
    out.voxels.shrink_to_fit();
  }
  return out;
}

Result<BuiltBrick> BrickBuilder::build(int level, glm::ivec3 brick) const {
  const SourceLevel& l = source_.level(level);
  CHECK(glm::all(glm::greaterThanEqual(brick, glm::ivec3(0))) &&
        glm::all(glm::lessThan(brick, grid(level))));
  const glm::ivec3 lo = glm::max(brick * brickSize_ - 1, glm::ivec3(0));
  const glm::ivec3 hi = glm::min(brick * brickSize_ + brickSize_ + 1, l.dims);
  const glm::ivec3 size = hi - lo;
  std::vector<std::byte> box(std::size_t(size.x) * size.y * size.z * bytesPerVoxel(source_.type()));
  TV_TRY(source_.readBox(level, lo, hi, box));
  BuiltBrick b = fromBox(source_.type(), l.dims, brickSize_, brick, lo, size, box);
  b.level = level;
  return b;
}

Result<std::vector<BuiltBrick>> BrickBuilder::build(int level, const BrickSet& set) const {
  CHECK(set.brickSize() == brickSize_ && set.grid() == grid(level));
  std::vector<BuiltBrick> out;
  out.reserve(set.size());
  for (std::uint64_t key : set.keys()) {
    auto b = build(level, set.brick(key));
    if (!b) return b.error();
    out.push_back(std::move(*b));
  }
  return out;
}

Result<std::vector<BuiltBrick>> BrickBuilder::buildLevel(int level) const {
  return build(level, BrickSet::all(source_.level(level).dims, brickSize_));
}

}  // namespace thinvol
