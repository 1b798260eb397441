// BrickBuilder: the voxels of one brick of a VolumeSource level as the GPU
// brick pool stores it (renderer's PagedVolume): a slot of (B + 2)³ voxels,
// the level's voxels [b B - 1, b B + B] per axis, clamped to the level's
// edge exactly as Volume::sampleIndex clamps (voxels beyond the edge repeat
// the edge voxel), so trilinear samples inside the brick's box equal those
// of the whole level. Also whether every voxel is one value (a uniform
// brick: the pool stores nothing) and the min/max over the slot (finite
// voxels only), the range empty-space skipping needs for the brick's box.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "scene/ChunkCache.hpp"
#include "scene/Residency.hpp"
#include "scene/Result.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol {

struct BuiltBrick {
  int level = 0;
  glm::ivec3 brick{0};
  bool uniform = false;
  double value = 0.0;  // every voxel's, when uniform
  // Over the slot's finite voxels (none: +inf, -inf, as Volume's bricks).
  double minValue = 0.0, maxValue = 0.0;
  std::vector<std::byte> voxels;  // (B + 2)³ of the source's type, x fastest; empty when uniform
};

class BrickBuilder {
 public:
  // brickSize B >= 1 (CHECKed). The source must outlive the builder.
  BrickBuilder(VolumeSource& source, int brickSize);

  int brickSize() const { return brickSize_; }
  int slotSize() const { return brickSize_ + 2; }
  // Bricks along each axis of a level.
  glm::ivec3 grid(int level) const;

  // One brick (inside grid(level), CHECKed), read with VolumeSource::readBox.
  Result<BuiltBrick> build(int level, glm::ivec3 brick) const;
  // Every brick of a set (its brickSize must be B, CHECKed), in key order.
  Result<std::vector<BuiltBrick>> build(int level, const BrickSet& set) const;
  // Every brick of a level.
  Result<std::vector<BuiltBrick>> buildLevel(int level) const;

  // The slot of brick b from a level's voxels [lo, lo + size) (x fastest)
  // that cover [b B - 1, b B + B + 1) ∩ [0, dims): the clamp, the uniform
  // test and the range.
  static BuiltBrick fromBox(VoxelType type, glm::ivec3 dims, int brickSize, glm::ivec3 brick,
                            glm::ivec3 lo, glm::ivec3 size, std::span<const std::byte> voxels);

  // The chunks of a level whose voxels brick b's slot reads (brick size B).
  static std::vector<ChunkKey> chunksOf(const SourceLevel& level, int levelIndex, int brickSize,
                                        glm::ivec3 brick);
  // Brick b of a level from the chunks resident in cache (no I/O: nullopt
  // when one of chunksOf is not resident), equal to build()'s.
  static std::optional<BuiltBrick> fromCache(ChunkCache& cache, int level, int brickSize,
                                             glm::ivec3 brick);

 private:
  VolumeSource& source_;
  int brickSize_;
};

}  // namespace thinvol
