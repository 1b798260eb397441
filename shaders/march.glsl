// One segment p + t r, t in [t0, t1], in the modes of spec §3: the rules of
// marchSegment in scene/src/RayMarch.cpp, in float. Needs volume_sampling.glsl.

struct Segment {
  vec3 anchorIdx;  // the curved point in index space
  vec3 dirIdx;     // index-space change per mm along dir
  vec3 dir;        // unit, physical
  float front, back;
};

// Clips [t0, t1] to the voxel-centre box [0, dims-1] in index space (slab test).
bool clipToVolume(Segment s, inout float t0, inout float t1) {
  vec3 hi = P.dims.xyz - 1.0;
  for (int a = 0; a < 3; ++a) {
    float o = s.anchorIdx[a], d = s.dirIdx[a];
    if (abs(d) < 1e-30) {
      if (o < 0.0 || o > hi[a]) return false;
      continue;
    }
    float ta = (0.0 - o) / d, tb = (hi[a] - o) / d;
    t0 = max(t0, min(ta, tb));
    t1 = min(t1, max(ta, tb));
  }
  return t1 > t0;
}

// Non-finite samples are missing data (docs/formats.md): transparent in
// dvr, ignored by mip, below the iso value. Tested on the bits, which no
// compiler may fold away as it may `v != v`.
bool finiteValue(float v) { return (floatBitsToUint(v) & 0x7f800000u) != 0x7f800000u; }

float tfRamp(float value) {
  float w = P.tf.y > P.tf.x ? P.tf.y - P.tf.x : 1e-30;
  return clamp((value - P.tf.x) / w, 0.0, 1.0);
}

float sampleAt(Segment s, float t) { return sampleIndex(s.anchorIdx + t * s.dirIdx); }

float headlight(vec3 n, vec3 dir) {
  float l = length(n);
  float d = finiteValue(l) && l > 0.0 ? abs(dot(n / l, dir)) : 1.0;
  return 0.2 + 0.8 * d;
}

vec4 isoColor(Segment s, float t) {
  float shade = headlight(gradientPhysical(s.anchorIdx + t * s.dirIdx), s.dir);
  vec3 base = vec3(1.0);
  if (P.mode.x == kModeIsoDistance) {
    // Spec §3: red before M_curv (t < 0, towards the viewer), blue behind it,
    // saturation growing with |t| up to the segment's length on that side.
    float len = t < 0.0 ? s.front : s.back;
    float sat = len > 0.0 ? min(1.0, abs(t) / len) : 0.0;
    base = t < 0.0 ? vec3(1.0, 1.0 - sat, 1.0 - sat) : vec3(1.0 - sat, 1.0 - sat, 1.0);
  }
  return vec4(base * shade, 1.0);
}

// --constant-thickness: the segment's scale 1 / |r·n|, clamped (as
// constantThicknessScale in scene/src/RayMarch.hpp); 1 when off.
float thicknessScale(float cosine) {
  return P.ext.flags.z != 0 ? 1.0 / max(abs(cosine), 1.0 / P.ext.thickness.x) : 1.0;
}

#include "skipping.glsl"
#include "preintegration.glsl"

vec4 marchSegment(Segment s, float t0, float t1) {
  float len = t1 - t0;
  if (!(len > 1e-12)) return vec4(0.0);  // zero-length segment: nothing to sample
  float h = P.march.x;
  // The CPU's guard against a count one too high is 1e-9 (double); float
  // needs more: front/back interpolated from equal vertex values wobble by an
  // ulp, and len / h = k (exactly, in double) must still give k steps.
  int n = max(1, int(ceil(len / h - 1e-4)));
  float dt = len / float(n);
  // Skipping pays only on segments longer than a brick (not the thin
  // view's usual few voxels, where the checks would cost more than they save).
  bool skip = essOn() && len * length(s.dirIdx) > float(P.ext.bricks.w);

  if (P.mode.x == kModeDvr && P.ext.flags.y != 0) return marchPreintegrated(s, t0, t1, n, dt, skip);

  if (P.mode.x == kModeDvr) {
    // Opacity per voxel length, corrected for the actual step.
    float exponent = dt / P.march.y;
    vec3 c = vec3(0.0);
    float a = 0.0;
    for (int k = 0; k < n; ++k) {
      float tk = t0 + (float(k) + 0.5) * dt;
      // Empty-space skipping: the whole steps whose samples lie in a brick
      // the transfer function maps to zero opacity.
      if (skip && dvrEmpty(brickRange(s, tk))) {
        int kn = nextOutside(s, tk, k, t0, dt, 0.5);
        if (kn > k + 1) {
          k = kn - 1;  // ++k follows
          continue;
        }
      }
      float value = sampleAt(s, tk);
      if (!finiteValue(value)) continue;
      float v = tfRamp(value);
      float alpha0 = min(1.0, v * P.tf.w);
      if (alpha0 <= 0.0) continue;
      float alpha = 1.0 - pow(1.0 - alpha0, exponent);
      c += (1.0 - a) * alpha * vec3(v);
      a += (1.0 - a) * alpha;
      if (a >= P.march.z) break;  // early ray termination
    }
    return vec4(c, a);
  }

  if (P.mode.x == kModeMip) {
    float vmax = -3.4e38;
    for (int k = 0; k < n; ++k) {
      float tk = t0 + (float(k) + 0.5) * dt;
      // Skipping: bricks whose maximum cannot raise the current one.
      if (skip && paddedMax(brickRange(s, tk)) <= vmax) {
        int kn = nextOutside(s, tk, k, t0, dt, 0.5);
        if (kn > k + 1) {
          k = kn - 1;
          continue;
        }
      }
      float value = sampleAt(s, tk);
      if (finiteValue(value)) vmax = max(vmax, value);
    }
    float v = tfRamp(vmax);
    return vec4(v);
  }

  // iso and iso-distance: the first of the n + 1 step ends at or above the
  // iso value, refined by bisection towards the previous step end.
  float prevT = t0;
  for (int k = 0; k <= n; ++k) {
    float t = t0 + float(k) * dt;
    // Skipping: step ends in bricks whose maximum is below the iso value;
    // prevT stays the last step end below it, as without skipping.
    if (skip && paddedMax(brickRange(s, t)) < P.tf.z) {
      int kn = min(nextOutside(s, t, k, t0, dt, 0.0), n + 1);
      if (kn > k + 1) {
        k = kn - 1;
        prevT = t0 + float(k) * dt;
        continue;
      }
    }
    float value = sampleAt(s, t);
    if (!finiteValue(value) || value < P.tf.z) {
      prevT = t;
      continue;
    }
    float lo = prevT, hi = t;
    if (k > 0) {
      for (int i = 0; i < P.mode.y; ++i) {
        float mid = 0.5 * (lo + hi);
        float m = sampleAt(s, mid);
        if (finiteValue(m) && m >= P.tf.z)
          hi = mid;
        else
          lo = mid;
      }
    }
    return isoColor(s, hi);
  }
  return vec4(0.0);
}
