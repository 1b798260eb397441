// The marching extras at the end of both passes' uniform blocks, mirrored by
// shaders/march_params.glsl (std140: only vec4-sized members).
#pragma once

#include <glm/glm.hpp>

namespace thinvol::gpu {

struct MarchUniforms {
  glm::ivec4 bricks;      // xyz: min/max brick count; w: brick size (voxels)
  glm::ivec4 flags;       // x: empty-space skipping, y: pre-integrated dvr, z: constant thickness
  glm::vec4 preint;       // table's vMin, (size - 1) / (vMax - vMin), size, its step h (mm)
  glm::ivec4 pieceGrid;   // xyz: texture pieces along each axis; w: their count
  glm::ivec4 pieceCells;  // xyz: cells (voxels - 1) per piece along each axis
  glm::vec4 thickness;    // x: the largest constant-thickness scale
};
static_assert(sizeof(MarchUniforms) == 6 * 16);

}  // namespace thinvol::gpu
