// The paged volume (renderer/src/PagedVolume.cpp): a pool of brick slots in
// one 3-D texture (binding 1, every array entry) and a page table (binding
// 10) per level of a multiresolution source. Level l's brick b (B voxels a
// side) owns the samples at level-l index x with floor((x + 0.5) / B) = b
// (clamped to the grid: the outer bricks reach to infinity), the boxes the
// min/max ranges of skipping.glsl use; its slot holds the voxels
// [b B - 1, b B + B] (B + 2 a side, clamped to the level's edge as
// Volume::sampleIndex clamps), all a trilinear sample in that box reads, so
// a slot sample equals a whole-volume sample bit for bit. The gradient's six
// samples are each resolved on their own: no wider apron is needed.
//
// A page entry is a slot index, kPageConstant (a uniform brick: its value is
// brickRanges[entry].x, nothing stored) or kPageAbsent; an absent brick is
// drawn from the finest coarser level resident at that position (the
// coarsest level is kept resident: never black). Needs brickRanges
// (binding 8, every level's bricks, indexed like the entries).
const int kMaxPagedLevels = 8;  // PagedVolume::kMaxLevels
const uint kPageAbsent = 0xFFFFFFFFu;
const uint kPageConstant = 0xFFFFFFFEu;

struct PagedLevel {
  vec4 fromLevel0[3];  // columns: level-0 index -> this level's index
  vec4 offset;         // xyz: its translation
  ivec4 dims;          // xyz: voxels; w: the level's first entry
  ivec4 grid;          // xyz: bricks; w: 1 when a brick of the level is mapped
};

layout(set = 0, binding = 10, std430) readonly buffer PageTable {
  ivec4 pageInfo;   // x: levels, y: brick size B, z: slot size B + 2
  ivec4 poolSlots;  // xyz: slots along the pool's axes
  PagedLevel pageLevels[kMaxPagedLevels];
  uint pageEntries[];  // per level, x fastest
};

// Per frame (zeroed before it): pixels that drew a sample from a coarser
// level, pixels whose march skipped empty bricks.
layout(set = 0, binding = 11, std430) buffer PageFeedback {
  uint fallbackPixels;
  uint skippingPixels;
};

bool gFellBack = false;
bool gSkipped = false;

struct PageRef {
  int level;
  ivec3 brick;
  uint entry;  // the page entry: slot, kPageConstant or kPageAbsent
  uint index;  // of the entry (and of its min/max)
  vec3 idx;    // the sample in the level's index space, clamped to its voxels
};

vec3 levelIndex(int l, vec3 idx0) {
  if (l == 0) return idx0;
  PagedLevel L = pageLevels[l];
  return mat3(L.fromLevel0[0].xyz, L.fromLevel0[1].xyz, L.fromLevel0[2].xyz) * idx0 +
         L.offset.xyz;
}

ivec3 pagedBrickOf(int l, vec3 x) {
  return clamp(ivec3(floor((x + 0.5) / float(pageInfo.y))), ivec3(0), pageLevels[l].grid.xyz - 1);
}

// The finest level resident at idx0 (a level-0 index inside its voxel box).
PageRef resolvePage(vec3 idx0) {
  PageRef r;
  for (int l = 0; l < pageInfo.x; ++l) {
    // A level with nothing mapped is passed by (the coarsest never is).
    if (pageLevels[l].grid.w == 0 && l + 1 < pageInfo.x) continue;
    r.level = l;
    r.idx = clamp(levelIndex(l, idx0), vec3(0.0), vec3(pageLevels[l].dims.xyz - 1));
    r.brick = pagedBrickOf(l, r.idx);
    ivec3 g = pageLevels[l].grid.xyz;
    r.index = uint(pageLevels[l].dims.w + (r.brick.z * g.y + r.brick.y) * g.x + r.brick.x);
    r.entry = pageEntries[r.index];
    if (r.entry != kPageAbsent) break;
  }
  return r;
}

// sampleIndex's paged case: idx is clamped to the level-0 voxel box; the
// same arithmetic as the one-texture case, on the slot's texels.
float samplePaged(vec3 idx) {
  PageRef r = resolvePage(idx);
  if (r.level > 0) gFellBack = true;
  if (r.entry == kPageAbsent) return 0.0;  // nothing resident (the caller broke the rule)
  if (r.entry == kPageConstant) return brickRanges[r.index].x;
  ivec3 d = pageLevels[r.level].dims.xyz;
  int s = int(r.entry);
  ivec3 slot = ivec3(s % poolSlots.x, (s / poolSlots.x) % poolSlots.y,
                     s / (poolSlots.x * poolSlots.y)) *
               pageInfo.z;
  ivec3 start = r.brick * pageInfo.y - 1 - slot;  // level voxel v is pool texel v - start
  vec3 x = r.idx;
  if (kShaderTrilinear) {
    ivec3 g0 = min(ivec3(floor(x)), d - 1);
    ivec3 i0 = g0 - start;
    ivec3 i1 = min(g0 + 1, d - 1) - start;
    vec3 f = x - vec3(g0);
    return THINVOL_TRILINEAR(0, i0, i1, f) * P.dims.w;
  }
  return texture(volumeTex[0], (x - vec3(start) + 0.5) / vec3(textureSize(volumeTex[0], 0))).r *
         P.dims.w;
}

// At the end of a fragment: counts it in the frame's feedback (skipping
// for either volume kind, the fallback for paged ones).
void pagedFeedback() {
  if (kPaged && gFellBack) atomicAdd(fallbackPixels, 1u);
  if (gSkipped) atomicAdd(skippingPixels, 1u);
}
