// Trilinear sampling of the volume in continuous index space (voxel centres
// at integer indices), in data units, clamped to the edge voxels: the rules
// of Volume::sampleIndex and Volume::gradientPhysical.
//
// Bricking: the volume may be split into up to kMaxVolumePieces 3-D textures
// (renderer/src/VolumeTexture.cpp), a grid of P.ext.pieceGrid pieces; piece
// p along an axis holds the voxels [p * cells, p * cells + cells] (one voxel
// shared with the next piece), so the cell [i0, i0 + 1] of a sample lies in
// piece min(i0 / cells, pieces - 1) entirely and the result is the same as
// with one texture. Unused slots repeat piece 0.
const int kMaxVolumePieces = 8;
layout(set = 0, binding = 1) uniform sampler3D volumeTex[kMaxVolumePieces];

// True for formats without linear filtering: interpolate eight texels here.
layout(constant_id = 0) const bool kShaderTrilinear = false;
// True for a volume in several texture pieces (the pipeline's variant).
layout(constant_id = 1) const bool kPieces = false;
// True for a paged volume: a brick pool and page tables (paged_sampling.glsl).
layout(constant_id = 2) const bool kPaged = false;

// The (min, max) per brick in data units, x fastest (skipping.glsl; paged:
// every level's bricks, indexed like the page entries).
layout(set = 0, binding = 8, std430) readonly buffer BrickRanges {
  vec2 brickRanges[];
};

// Constant indices only: no descriptor-indexing features needed.
#define THINVOL_PIECE_SWITCH(piece, EXPR) \
  switch (piece) {                        \
    case 0: EXPR(0); break;               \
    case 1: EXPR(1); break;               \
    case 2: EXPR(2); break;               \
    case 3: EXPR(3); break;               \
    case 4: EXPR(4); break;               \
    case 5: EXPR(5); break;               \
    case 6: EXPR(6); break;               \
    default: EXPR(7); break;              \
  }

// The eight texels around idx in one texture, interpolated in float.
#define THINVOL_TRILINEAR(k, i0, i1, f)                                                   \
  mix(mix(mix(texelFetch(volumeTex[k], i0, 0).r,                                          \
              texelFetch(volumeTex[k], ivec3(i1.x, i0.y, i0.z), 0).r, f.x),               \
          mix(texelFetch(volumeTex[k], ivec3(i0.x, i1.y, i0.z), 0).r,                     \
              texelFetch(volumeTex[k], ivec3(i1.x, i1.y, i0.z), 0).r, f.x),               \
          f.y),                                                                           \
      mix(mix(texelFetch(volumeTex[k], ivec3(i0.x, i0.y, i1.z), 0).r,                     \
              texelFetch(volumeTex[k], ivec3(i1.x, i0.y, i1.z), 0).r, f.x),               \
          mix(texelFetch(volumeTex[k], ivec3(i0.x, i1.y, i1.z), 0).r,                     \
              texelFetch(volumeTex[k], i1, 0).r, f.x),                                    \
          f.y),                                                                           \
      f.z)

// Several pieces: the one holding the cell (float division, robust: the
// numerator g0 + 0.5 is never within 0.5 / cells of a multiple).
float samplePieces(vec3 idx, ivec3 d) {
  ivec3 g0 = min(ivec3(floor(idx)), d - 1);
  ivec3 pc = min(ivec3(floor((vec3(g0) + 0.5) / vec3(P.ext.pieceCells.xyz))),
                 P.ext.pieceGrid.xyz - 1);
  int piece = (pc.z * P.ext.pieceGrid.y + pc.y) * P.ext.pieceGrid.x + pc.x;
  ivec3 start = pc * P.ext.pieceCells.xyz;
  float v;
  if (kShaderTrilinear) {
    ivec3 i0 = g0 - start;
    ivec3 i1 = min(g0 + 1, d - 1) - start;
    vec3 f = idx - vec3(g0);
#define THINVOL_PIECE_TRILINEAR(k) v = THINVOL_TRILINEAR(k, i0, i1, f)
    THINVOL_PIECE_SWITCH(piece, THINVOL_PIECE_TRILINEAR)
#undef THINVOL_PIECE_TRILINEAR
  } else {
#define THINVOL_FILTER(k) \
  v = texture(volumeTex[k], (idx - vec3(start) + 0.5) / vec3(textureSize(volumeTex[k], 0))).r
    THINVOL_PIECE_SWITCH(piece, THINVOL_FILTER)
#undef THINVOL_FILTER
  }
  return v;
}

#include "paged_sampling.glsl"

float sampleIndex(vec3 idx) {
  ivec3 d = ivec3(P.dims.xyz);
  idx = clamp(idx, vec3(0.0), vec3(d - 1));
  if (kPaged) return samplePaged(idx);
  if (kPieces) return samplePieces(idx, d) * P.dims.w;
  if (kShaderTrilinear) {
    ivec3 i0 = min(ivec3(floor(idx)), d - 1);
    ivec3 i1 = min(i0 + 1, d - 1);
    vec3 f = idx - vec3(i0);
    return THINVOL_TRILINEAR(0, i0, i1, f) * P.dims.w;
  }
  // Texel centres at (i + 0.5) / dim; clamp-to-edge = the CPU's clamp.
  return texture(volumeTex[0], (idx + 0.5) / P.dims.xyz).r * P.dims.w;
}

// Central differences half a voxel either side along each index axis, then
// the chain rule to physical axes (value / mm).
vec3 gradientPhysical(vec3 idx) {
  vec3 g;
  g.x = sampleIndex(idx + vec3(0.5, 0.0, 0.0)) - sampleIndex(idx - vec3(0.5, 0.0, 0.0));
  g.y = sampleIndex(idx + vec3(0.0, 0.5, 0.0)) - sampleIndex(idx - vec3(0.0, 0.5, 0.0));
  g.z = sampleIndex(idx + vec3(0.0, 0.0, 0.5)) - sampleIndex(idx - vec3(0.0, 0.0, 0.5));
  return mat3(P.gradientToPhysical) * g;
}
