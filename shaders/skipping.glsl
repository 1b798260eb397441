// Empty-space skipping (RenderParams::emptySpaceSkipping) over the volume's
// min/max bricks (Volume::bricks(), binding 8): brick b along an axis covers
// the index box [b * size - 0.5, (b + 1) * size - 0.5) (the outer bricks
// reach to infinity, where samples clamp to the edge), and its range, taken
// over the voxels [b * size - 1, (b + 1) * size] (the apron), bounds every
// trilinear sample in that box with half a voxel to spare on either side.
// A march skips whole steps, so the samples it does take are the ones taken
// without skipping, at the same t: the image does not change. Needs
// march.glsl's Segment; the ranges (binding 8) are declared in
// volume_sampling.glsl.
//
// Paged (paged_sampling.glsl): the range is that of the brick a sample
// resolves to (a coarser level's where the finer ones are absent), and a
// skip ends where the sample leaves the box of any brick it passed on the
// way (levels 0 .. the resolved one): inside all of them it resolves the
// same.

bool essOn() { return P.ext.flags.x != 0; }

ivec3 brickOf(vec3 idx) {
  return clamp(ivec3(floor((idx + 0.5) / float(P.ext.bricks.w))), ivec3(0),
               P.ext.bricks.xyz - 1);
}

// The (min, max) of the brick holding the sample at t.
vec2 brickRange(Segment s, float t) {
  if (kPaged) {
    PageRef r = resolvePage(clamp(s.anchorIdx + t * s.dirIdx, vec3(0.0), P.dims.xyz - 1.0));
    return r.entry == kPageAbsent ? vec2(0.0) : brickRanges[r.index];
  }
  ivec3 b = brickOf(s.anchorIdx + t * s.dirIdx);
  return brickRanges[(b.z * P.ext.bricks.y + b.y) * P.ext.bricks.x + b.x];
}

// A brick's maximum raised by a few float ulps, so that a sample rounded up
// past it (texel * scale in float) is never skipped wrongly.
float paddedMax(vec2 range) { return range.y + 1e-5 * max(1.0, abs(range.y)); }

// dvr: every sample in the brick maps to zero opacity.
bool dvrEmpty(vec2 range) { return P.tf.w <= 0.0 || paddedMax(range) <= P.tf.x; }

// Samples sit at t0 + (j + offset) dt. Given sample k at t in some brick,
// the first j > k that may lie outside that brick: every sample in [k, j)
// lies inside it (the ceil may round one sample past the exit, within the
// half-voxel margin).
// The exit from level l's brick of the sample at idx0 (level-0 index) along
// the level-0 index direction d0.
float pagedExit(int l, vec3 idx0, vec3 d0, float t) {
  vec3 x = levelIndex(l, idx0);
  vec3 dx = levelIndex(l, idx0 + d0) - x;
  ivec3 b = pagedBrickOf(l, clamp(x, vec3(0.0), vec3(pageLevels[l].dims.xyz - 1)));
  ivec3 g = pageLevels[l].grid.xyz;
  float size = float(pageInfo.y);
  float tExit = 3.0e38;
  for (int a = 0; a < 3; ++a) {
    if (dx[a] > 0.0 && b[a] < g[a] - 1)
      tExit = min(tExit, t + (float(b[a] + 1) * size - 0.5 - x[a]) / dx[a]);
    else if (dx[a] < 0.0 && b[a] > 0)
      tExit = min(tExit, t + (float(b[a]) * size - 0.5 - x[a]) / dx[a]);
  }
  return tExit;
}

int nextOutside(Segment s, float t, int k, float t0, float dt, float offset) {
  vec3 idx = s.anchorIdx + t * s.dirIdx;
  if (kPaged) {
    vec3 c = clamp(idx, vec3(0.0), P.dims.xyz - 1.0);
    int level = resolvePage(c).level;
    float tx = 3.0e38;
    for (int l = 0; l <= level; ++l) tx = min(tx, pagedExit(l, c, s.dirIdx, t));
    int kn = max(k + 1, int(ceil(min((tx - t0) / dt - offset, 1.0e9))));
    if (kn > k + 1) gSkipped = true;
    return kn;
  }
  ivec3 b = brickOf(idx);
  float size = float(P.ext.bricks.w);
  float tExit = 3.0e38;
  for (int a = 0; a < 3; ++a) {
    float d = s.dirIdx[a];
    if (d > 0.0 && b[a] < P.ext.bricks[a] - 1)
      tExit = min(tExit, t + (float(b[a] + 1) * size - 0.5 - idx[a]) / d);
    else if (d < 0.0 && b[a] > 0)
      tExit = min(tExit, t + (float(b[a]) * size - 0.5 - idx[a]) / d);
  }
  float x = min((tExit - t0) / dt - offset, 1.0e9);
  int kn = max(k + 1, int(ceil(x)));
  if (kn > k + 1) gSkipped = true;
  return kn;
}
