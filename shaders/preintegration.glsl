// Pre-integrated dvr (RenderParams::preintegrated): the table of
// scene/include/scene/Preintegration.hpp (binding 9, float) over the
// transfer function's window, looked up bilinearly per step from the values
// at its two ends, split at the window's ends, with the same step correction
// and the same rules as PreintegrationTable::lookup; marched as marchSegment does in
// scene/src/RayMarch.cpp. Needs march.glsl and skipping.glsl.
layout(set = 0, binding = 9, std430) readonly buffer PreintegrationTable {
  vec4 preintTable[];  // [back * size + front]: premultiplied rgb, alpha for one step of h
};

// One piece with both ends inside the table's range [vMin, vMax].
vec4 preintInside(float front, float back, float dt) {
  int size = int(P.ext.preint.z);
  float hi = float(size - 1);
  float uf = (front - P.ext.preint.x) * P.ext.preint.y;
  float ub = (back - P.ext.preint.x) * P.ext.preint.y;
  uf = uf > 0.0 ? min(uf, hi) : 0.0;
  ub = ub > 0.0 ? min(ub, hi) : 0.0;
  int f0 = min(int(uf), size - 2), b0 = min(int(ub), size - 2);
  float wf = uf - float(f0), wb = ub - float(b0);
  int i = b0 * size + f0;
  vec4 e = mix(mix(preintTable[i], preintTable[i + 1], wf),
               mix(preintTable[i + size], preintTable[i + size + 1], wf), wb);
  if (!(e.a > 0.0)) return vec4(0.0);
  float alpha = e.a >= 1.0 ? 1.0 : 1.0 - pow(1.0 - e.a, dt / P.ext.preint.w);
  return vec4(e.rgb * (alpha / e.a), alpha);
}

// A step split where its value crosses the window's ends, each piece with
// its ends clamped into the table's range (PreintegrationTable::lookup).
vec4 preintLookup(float front, float back, float dt) {
  // Missing (non-finite) ends, or both ends at or below the window start:
  // the whole step is transparent.
  if (P.tf.w <= 0.0 || !finiteValue(front) || !finiteValue(back)) return vec4(0.0);
  float lo = P.ext.preint.x;
  float hi = P.tf.y > P.tf.x ? P.tf.y : lo + (P.ext.preint.z - 1.0) / P.ext.preint.y;
  if (front <= lo && back <= lo) return vec4(0.0);
  if (min(front, back) >= lo && max(front, back) <= hi) return preintInside(front, back, dt);
  float dv = back - front;
  float cut[4] = float[4](0.0, 1.0, 1.0, 1.0);
  int n = 1;
  float ua = (lo - front) / dv, ub = (hi - front) / dv;
  if (ua > 0.0 && ua < 1.0) cut[n++] = ua;
  if (ub > 0.0 && ub < 1.0) cut[n++] = ub;
  if (n == 3 && cut[1] > cut[2]) {
    float t = cut[1];
    cut[1] = cut[2];
    cut[2] = t;
  }
  cut[n++] = 1.0;
  vec4 sum = vec4(0.0);
  for (int i = 0; i + 1 < n; ++i) {
    float len = (cut[i + 1] - cut[i]) * dt;
    if (!(len > 0.0)) continue;
    float va = clamp(front + cut[i] * dv, lo, hi), vb = clamp(front + cut[i + 1] * dv, lo, hi);
    if (va <= lo && vb <= lo) continue;
    vec4 e = preintInside(va, vb, len);
    sum += (1.0 - sum.a) * e;
  }
  return sum;
}

// The n step midpoints (post-classification's samples) and the two segment
// ends t0, t1; the slab between two consecutive ones (dt, dt / 2 at the
// ends) looked up from its end values.
vec4 marchPreintegrated(Segment s, float t0, float t1, int n, float dt, bool skip) {
  vec3 c = vec3(0.0);
  float a = 0.0;
  float front = sampleAt(s, t0 + 0.5 * dt);
  vec4 e = preintLookup(sampleAt(s, t0), front, 0.5 * dt);
  c += e.rgb;
  a += e.a;
  if (a >= P.march.z) return vec4(c, a);
  bool haveFront = true;
  for (int k = 0; k + 1 < n; ++k) {
    float tk = t0 + (float(k) + 0.5) * dt;
    // Samples k .. kn-1 in bricks below the window: the slabs between them
    // are transparent; the slab from kn-1 to kn is looked up as usual.
    if (skip && dvrEmpty(brickRange(s, tk))) {
      int kn = nextOutside(s, tk, k, t0, dt, 0.5);
      if (kn - 1 > k) {
        k = kn - 2;  // ++k follows
        haveFront = false;
        continue;
      }
    }
    if (!haveFront) front = sampleAt(s, tk);
    float back = sampleAt(s, t0 + (float(k + 1) + 0.5) * dt);
    e = preintLookup(front, back, dt);
    front = back;
    haveFront = true;
    if (e.a <= 0.0) continue;
    c += (1.0 - a) * e.rgb;
    a += (1.0 - a) * e.a;
    if (a >= P.march.z) return vec4(c, a);  // early ray termination
  }
  if (!haveFront) front = sampleAt(s, t0 + (float(n - 1) + 0.5) * dt);
  e = preintLookup(front, sampleAt(s, t1), 0.5 * dt);
  c += (1.0 - a) * e.rgb;
  a += (1.0 - a) * e.a;
  return vec4(c, a);
}
