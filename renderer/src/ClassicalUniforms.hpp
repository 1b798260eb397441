// The classical pass's uniform block, mirrored by shaders/classical_common.glsl
// (std140: only vec4/mat4 members, so no hidden padding).
#pragma once

#include <glm/glm.hpp>

#include "MarchUniforms.hpp"

namespace thinvol::gpu {

struct ClassicalUniforms {
  glm::mat4 clipFromVolume;      // physical, relative to the volume centre -> clip space
  glm::mat4 indexFromPhysical;   // upper 3x3: M^{-1} (directions, mm -> index)
  glm::mat4 gradientToPhysical;  // upper 3x3: M^{-T}
  glm::vec4 eye;                 // xyz: eye, same frame; w: 1 perspective, 0 orthographic
  glm::vec4 forward;             // xyz: unit view direction; w: 1 / depth range (mm)
  glm::vec4 right;               // xyz: right * tanX, or right * orthoWidth / 2
  glm::vec4 up;                  // xyz: up * tanY, or up * orthoHeight / 2
  glm::vec4 dims;                // xyz: dims; w: texture value -> data units
  glm::vec4 centreIndex;         // xyz: index of the volume centre
  glm::vec4 tf;                  // tfMin, tfMax, iso, opacityScale
  glm::vec4 march;               // step h (mm), min spacing, early termination alpha, -
  glm::ivec4 mode;               // RenderMode, isoRefinement, crop on, surface on
  glm::vec4 cropLo, cropHi;      // xyz: the crop box, same frame
  glm::vec4 viewport;            // width, height
  glm::vec4 surfaceColor;        // rgb: M_curv's base colour
  MarchUniforms ext;             // MarchUniforms.hpp (keep last)
};
static_assert(sizeof(ClassicalUniforms) == 3 * 64 + 13 * 16 + sizeof(MarchUniforms));

}  // namespace thinvol::gpu
