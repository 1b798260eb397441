// The thin pass's uniform block, mirrored by shaders/thin_common.glsl
// (std140: only vec4/mat4 members, so no hidden padding).
#pragma once

#include <glm/glm.hpp>

#include "MarchUniforms.hpp"

namespace thinvol::gpu {

struct ThinUniforms {
  glm::mat4 clipFromFlat;        // M_flat (relative to its box centre) -> clip space
  glm::vec4 eye;                 // xyz: eye, same frame; w: 1 perspective, 0 orthographic
  glm::vec4 forward;             // xyz: the view direction of an orthographic camera
  glm::mat4 indexFromPhysical;   // upper 3x3: M^{-1} (directions, mm -> index)
  glm::mat4 gradientToPhysical;  // upper 3x3: M^{-T}
  glm::vec4 dims;                // xyz: dims; w: texture value -> data units
  glm::vec4 originIndex;         // xyz: index of the curved positions' origin
  glm::vec4 tf;                  // tfMin, tfMax, iso, opacityScale
  glm::vec4 march;               // step h (mm), min spacing, early termination alpha, -
  glm::ivec4 mode;               // RenderMode, isoRefinement, -, -
  glm::vec4 tol;                 // zeroNormal, parallelTangent, -, -
  MarchUniforms ext;             // MarchUniforms.hpp (keep last)
};
static_assert(sizeof(ThinUniforms) == 3 * 64 + 8 * 16 + sizeof(MarchUniforms));

}  // namespace thinvol::gpu
