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

// n voxels of one value in the type's bytes.
std::vector<std::byte> uniformRow(VoxelType type, double value, std::size_t n) {
  const std::size_t vb = bytesPerVoxel(type);
  std::byte one[4];
  switch (type) {
    case VoxelType::U8: {
      const auto v = std::uint8_t(value);
      std::memcpy(one, &v, 1);
      break;
    }
    case VoxelType::I16: {
      const auto v = std::int16_t(value);
      std::memcpy(one, &v, 2);
      break;
    }
    case VoxelType::U16: {
      const auto v = std::uint16_t(value);
      std::memcpy(one, &v, 2);
      break;
    }
    case VoxelType::F32: {
      const auto v = float(value);
      std::memcpy(one, &v, 4);
      break;
    }
  }
  std::vector<std::byte> row(n * vb);
  for (std::size_t i = 0; i < n; ++i) std::memcpy(row.data() + i * vb, one, vb);
  return row;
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

std::vector<ChunkKey> BrickBuilder::chunksOf(const SourceLevel& l, int level, int brickSize,
                                             glm::ivec3 brick) {
  const glm::ivec3 lo = glm::max(brick * brickSize - 1, glm::ivec3(0));
  const glm::ivec3 hi = glm::min(brick * brickSize + brickSize + 1, l.dims);
  const glm::ivec3 c0 = lo / l.chunk, c1 = (hi - 1) / l.chunk;
  std::vector<ChunkKey> keys;
  for (int z = c0.z; z <= c1.z; ++z)
    for (int y = c0.y; y <= c1.y; ++y)
      for (int x = c0.x; x <= c1.x; ++x) keys.push_back({level, {x, y, z}});
  return keys;
}

std::optional<BuiltBrick> BrickBuilder::fromCache(ChunkCache& cache, int level, int brickSize,
                                                  glm::ivec3 brick) {
  const VolumeSource& source = cache.source();
  const SourceLevel& l = source.level(level);
  const std::vector<ChunkKey> keys = chunksOf(l, level, brickSize, brick);
  std::vector<std::shared_ptr<const CachedChunk>> chunks;
  chunks.reserve(keys.size());
  for (const ChunkKey& k : keys) {
    chunks.push_back(cache.find(k));
    if (!chunks.back()) return std::nullopt;
  }
  const std::size_t vb = bytesPerVoxel(source.type());
  const glm::ivec3 lo = glm::max(brick * brickSize - 1, glm::ivec3(0));
  const glm::ivec3 hi = glm::min(brick * brickSize + brickSize + 1, l.dims);
  const glm::ivec3 size = hi - lo;
  std::vector<std::byte> box(std::size_t(size.x) * size.y * size.z * vb);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const CachedChunk& c = *chunks[i];
    const glm::ivec3 clo = keys[i].chunk * l.chunk;
    const glm::ivec3 a = glm::max(lo, clo), b = glm::min(hi, clo + l.chunk);
    const std::size_t run = std::size_t(b.x - a.x) * vb;
    std::vector<std::byte> fill;
    if (c.uniform) fill = uniformRow(source.type(), c.value, std::size_t(b.x - a.x));
    for (int z = a.z; z < b.z; ++z)
      for (int y = a.y; y < b.y; ++y) {
        std::byte* dst =
            box.data() + ((std::size_t(z - lo.z) * size.y + (y - lo.y)) * size.x + (a.x - lo.x)) * vb;
        if (c.uniform) {
          std::memcpy(dst, fill.data(), run);
        } else {
          const glm::ivec3 q = glm::ivec3(a.x, y, z) - clo;
          std::memcpy(dst,
                      c.bytes.data() + ((std::size_t(q.z) * l.chunk.y + q.y) * l.chunk.x + q.x) * vb,
                      run);
        }
      }
  }
  BuiltBrick out = fromBox(source.type(), l.dims, brickSize, brick, lo, size, box);
  out.level = level;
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
