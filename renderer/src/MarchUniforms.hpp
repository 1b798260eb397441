// The marching extras at the end of both passes' uniform blocks, mirrored by
// shaders/march_params.glsl (std140: only vec4-sized members).
#pragma once

#include <glm/glm.hpp>

#include "renderer/Buffer.hpp"
#include "renderer/Device.hpp"
#include "renderer/DeviceHandle.hpp"
#include "scene/Preintegration.hpp"
#include "scene/RenderParams.hpp"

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

// The members both volume kinds fill alike (flags, preint, thickness):
// rebuilds the pre-integration table (host-visible `table`, its CPU copy
// `tableCpu`) when p needs one that differs from the current.
void prepareMarch(const RenderParams& p, double minSpacing, bool haveBricks, Buffer& table, PreintegrationTable& tableCpu, MarchUniforms& u);
// The (zeroed) host-visible buffer of the pre-integration table.
Result<Buffer> createPreintegrationBuffer(const Device& device, MemoryAllocator& allocator);
// The frame's feedback counters (binding 11, shaders/paged_sampling.glsl:
// pixels that fell back to a coarser level, pixels whose march skipped
// empty bricks): a zeroed host-read buffer, zeroed before each frame, read
// after it.
Result<Buffer> createFeedbackBuffer(const Device& device, MemoryAllocator& allocator,
                                    const char* name);
void resetFeedback(Buffer& feedback);
glm::u64vec2 readFeedback(const Buffer& feedback);
// The sampler of a volume texture or the brick pool: linear or nearest,
// clamped to the edge (= the CPU's clamp of the index to [0, dims-1]).
DeviceHandle<VkSampler> createVolumeSampler(const Device& device, bool linear, const char* name);

}  // namespace thinvol::gpu
