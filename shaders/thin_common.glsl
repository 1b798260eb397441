// The thin pass's uniform block (mirrors renderer/src/ThinUniforms.hpp).
#include "march_params.glsl"

layout(set = 0, binding = 0, std140) uniform ThinParams {
  mat4 clipFromFlat;        // M_flat (relative to its box centre) -> clip space
  vec4 eye;                 // xyz: eye in that frame; w: 1 perspective, 0 orthographic
  vec4 forward;             // xyz: view direction of an orthographic camera
  mat4 indexFromPhysical;   // upper 3x3: M^{-1}
  mat4 gradientToPhysical;  // upper 3x3: M^{-T}
  vec4 dims;                // xyz: dims; w: texture value -> data units
  vec4 originIndex;         // xyz: index of the curved positions' origin
  vec4 tf;                  // tfMin, tfMax, iso, opacityScale
  vec4 march;               // step h (mm), min spacing, early termination alpha, -
  ivec4 mode;               // RenderMode (0 dvr, 1 iso, 2 iso-distance, 3 mip), isoRefinement
  vec4 tol;                 // zeroNormal, parallelTangent
  MarchExtra ext;           // march_params.glsl (keep last)
} P;

const int kModeDvr = 0;
const int kModeIso = 1;
const int kModeIsoDistance = 2;
const int kModeMip = 3;
