// The classical pass's uniform block (mirrors renderer/src/ClassicalUniforms.hpp).
// Named P with the members march.glsl and volume_sampling.glsl read (dims,
// gradientToPhysical, tf, march, mode), so both are shared with the thin pass.
// Positions are relative to the volume centre, so large physical coordinates
// keep float precision.
#include "march_params.glsl"

layout(set = 0, binding = 0, std140) uniform ClassicalParams {
  mat4 clipFromVolume;      // physical, relative to the volume centre -> clip space
  mat4 indexFromPhysical;   // upper 3x3: M^{-1}
  mat4 gradientToPhysical;  // upper 3x3: M^{-T}
  vec4 eye;                 // xyz: eye; w: 1 perspective, 0 orthographic
  vec4 forward;             // xyz: unit view direction; w: 1 / (depth range in mm)
  vec4 right;               // xyz: right * tanX (perspective) or * orthoWidth / 2
  vec4 up;                  // xyz: up * tanY (perspective) or * orthoHeight / 2
  vec4 dims;                // xyz: dims; w: texture value -> data units
  vec4 centreIndex;         // xyz: index of the volume centre
  vec4 tf;                  // tfMin, tfMax, iso, opacityScale
  vec4 march;               // step h (mm), min spacing, early termination alpha, -
  ivec4 mode;               // RenderMode, isoRefinement, crop on, surface on
  vec4 cropLo;              // xyz: crop box, same frame
  vec4 cropHi;
  vec4 viewport;            // width, height (pixels)
  vec4 surfaceColor;        // rgb: M_curv's base colour
  MarchExtra ext;           // march_params.glsl (keep last)
} P;

const int kModeDvr = 0;
const int kModeIso = 1;
const int kModeIsoDistance = 2;
const int kModeMip = 3;

// Is a point (same frame as eye) inside the voxel-centre box and the crop box?
bool insideBoxes(vec3 p) {
  vec3 idx = mat3(P.indexFromPhysical) * p + P.centreIndex.xyz;
  vec3 hi = P.dims.xyz - 1.0;
  if (any(lessThan(idx, vec3(0.0))) || any(greaterThan(idx, hi))) return false;
  if (P.mode.z != 0 && (any(lessThan(p, P.cropLo.xyz)) || any(greaterThan(p, P.cropHi.xyz))))
    return false;
  return true;
}
