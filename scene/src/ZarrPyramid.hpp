// The 2x2x2 means of the pyramid thinvol convert writes (ZarrWriter): one
// coarse slice from two fine slices (the streaming order), or a coarse box
// from the fine box under it (the tiled order); both give the same voxels.
#pragma once

#include <cstddef>

#include <glm/glm.hpp>

#include "scene/Volume.hpp"

namespace thinvol::zarr {

// One coarse slice from two fine slices of fine.x * fine.y voxels (the same
// slice twice at an odd end): the 2x2x2 mean, indices clamped at odd x/y
// ends, integers rounded half up.
void meanOfSlices(VoxelType t, const std::byte* a, const std::byte* b, glm::ivec2 fine,
                  std::byte* out);

// The coarse voxels [lo, hi) of a level whose finer level has fineDims, from
// the fine voxels [2 lo, min(2 hi, fineDims)) (x fastest): voxel v is the
// mean of the fine voxels 2 v + {0, 1} per axis, clamped to fineDims - 1,
// summed in meanOfSlices' order (bit-equal to it).
void meanOfBox(VoxelType t, const std::byte* fine, glm::ivec3 fineDims, glm::ivec3 lo,
               glm::ivec3 hi, std::byte* out);

}  // namespace thinvol::zarr
