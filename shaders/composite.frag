#version 450
// The world-in-miniature's composite (renderer/src/CompositePass.hpp): per
// pixel, the pieces its ray meets, ordered by distance t along the ray
// (the views' frame, relative to M_flat's box centre, unit direction):
//   the panel: M_flat's plane z = 0 (spec §2), where the thin layer has alpha > 0;
//   the miniature: the entry of the voxel-centre box (∩ the crop box), where
//     the miniature layer (the classical view at the same rays) has alpha > 0;
//   its outline: within 0.75 px of an edge of the face the ray enters the
//     (crop) box by;
//   the pedestal: an opaque box in volume coordinates, Lambert-lit grey;
// composited front to back with premultiplied "over". Exact for disjoint
// convex pieces; where the panel is pushed into the box the panel's plane
// and the box's entry order the two layers as wholes (approximate).
#extension GL_GOOGLE_include_directive : require
#include "views.glsl"

layout(set = 0, binding = 0) uniform sampler2DArray thinLayer;
layout(set = 0, binding = 1) uniform sampler2DArray miniLayer;
// A storage buffer (std430 = std140 here: every member is 16-byte aligned):
// see CompositePass.cpp for why not a uniform buffer.
layout(set = 0, binding = 2, std430) readonly buffer CompositeParams {
  mat4 indexFromFrame;   // affine: frame -> volume index coordinates
  mat4 volumeFromFrame;  // affine: frame -> volume physical, relative to its centre
  vec4 dims;             // xyz: the voxel-centre box is [0, dims - 1]
  vec4 spacing;          // xyz: mm per index step; w: world mm per volume mm
  vec4 cropLo, cropHi;   // volume physical, relative to the centre
  vec4 pedestalLo, pedestalHi;
  vec4 light;            // xyz: unit light direction (volume); w: ambient
  vec4 pedestalColor;    // rgb: the grey
  vec4 outlineColor;     // premultiplied
  ivec4 flags;           // crop on, pedestal on, outline on, -
  vec4 plane;            // x: z of M_flat's plane in the frame
  vec4 miniArea;         // pixels x0, y0, x1, y1: where the miniature layer was written
  vec4 screenArea;       // pixels x0, y0, x1, y1: where any piece but the panel can be
} C;

layout(location = 0) out vec4 outColor;  // premultiplied rgba

const float kFar = 3.0e38;

// The slab test of the ray o + t d against [lo, hi]: [t0, t1] and the axis
// (0..2) of the face the ray enters by (-1: it starts inside).
bool slab(vec3 o, vec3 d, vec3 lo, vec3 hi, out float t0, out float t1, out int axis) {
  t0 = -kFar;
  t1 = kFar;
  axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (abs(d[a]) < 1e-30) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    float ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    float tn = min(ta, tb);
    if (tn > t0) {
      t0 = tn;
      axis = a;
    }
    t1 = min(t1, max(ta, tb));
  }
  return t1 > max(t0, 0.0);
}

// Distance (mm of the box's own axes, scaled by unit) from the entry point q
// on the face of `axis` to the nearest edge of that face.
float edgeDistance(vec3 q, vec3 lo, vec3 hi, int axis, vec3 unit) {
  float d = kFar;
  for (int a = 0; a < 3; ++a) {
    if (a == axis) continue;
    d = min(d, min(q[a] - lo[a], hi[a] - q[a]) * unit[a]);
  }
  return d;
}

void main() {
  // The pixel's ray, as classical.frag forms it (Camera::rayThrough).
  ViewData view = V.views[viewIndex()];
  float ndcX = 2.0 * gl_FragCoord.x / view.viewport.x - 1.0;
  float ndcY = 1.0 - 2.0 * gl_FragCoord.y / view.viewport.y;
  bool perspective = view.eye.w > 0.5;
  vec3 origin, dir;
  if (perspective) {
    origin = view.eye.xyz;
    dir = normalize(view.rayForward.xyz + ndcX * view.right.xyz + ndcY * view.up.xyz);
  } else {
    origin = view.eye.xyz + ndcX * view.right.xyz + ndcY * view.up.xyz;
    dir = view.forward.xyz;
  }
  // One pixel's width (frame mm) at distance t.
  float pixelScale = 2.0 * length(view.right.xyz) / view.viewport.x;

  ivec3 texel = ivec3(gl_FragCoord.xy, viewIndex());
  vec4 thin = texelFetch(thinLayer, texel, 0);
  // Outside the rectangle of the box, the outline and the pedestal on
  // screen: the panel alone (what the composite of it alone gives).
  if (any(lessThan(gl_FragCoord.xy, C.screenArea.xy)) ||
      any(greaterThanEqual(gl_FragCoord.xy, C.screenArea.zw))) {
    outColor = clamp(thin, vec4(0.0), vec4(1.0));
    return;
  }
  // The classical pass wrote only the box's rectangle on screen.
  bool inArea = all(greaterThanEqual(gl_FragCoord.xy, C.miniArea.xy)) &&
                all(lessThan(gl_FragCoord.xy, C.miniArea.zw));
  vec4 mini = inArea ? texelFetch(miniLayer, texel, 0) : vec4(0.0);

  // Up to four pieces: t and premultiplied colour, kept in insertion order
  // on ties (the outline before the volume it frames).
  float ts[4];
  vec4 cs[4];
  int n = 0;
  if (thin.a > 0.0) {
    float tp = abs(dir.z) > 1e-30 ? (C.plane.x - origin.z) / dir.z : 0.0;
    ts[n] = max(tp, 0.0);
    cs[n] = thin;
    ++n;
  }

  vec3 oI = (C.indexFromFrame * vec4(origin, 1.0)).xyz;
  vec3 dI = mat3(C.indexFromFrame) * dir;
  vec3 oV = (C.volumeFromFrame * vec4(origin, 1.0)).xyz;
  vec3 dV = mat3(C.volumeFromFrame) * dir;
  float v0, v1, c0, c1;
  int va, ca;
  bool inBox = slab(oI, dI, vec3(0.0), C.dims.xyz - 1.0, v0, v1, va);
  bool crop = C.flags.x != 0;
  bool inCrop = crop && slab(oV, dV, C.cropLo.xyz, C.cropHi.xyz, c0, c1, ca);
  if (C.flags.z != 0) {
    // The outline frames the crop box if there is one, else the volume box.
    bool hit = crop ? inCrop : inBox;
    float t0 = crop ? c0 : v0;
    int axis = crop ? ca : va;
    if (hit && axis >= 0 && t0 > 0.0) {
      float d = crop ? edgeDistance(oV + t0 * dV, C.cropLo.xyz, C.cropHi.xyz, axis, vec3(1.0))
                     : edgeDistance(oI + t0 * dI, vec3(0.0), C.dims.xyz - 1.0, axis,
                                    C.spacing.xyz);
      float px = perspective ? t0 * pixelScale : pixelScale;
      if (d * C.spacing.w < 0.75 * px) {
        ts[n] = t0;
        cs[n] = C.outlineColor;
        ++n;
      }
    }
  }
  if (mini.a > 0.0) {
    float t0 = max(v0, 0.0);
    if (crop) t0 = max(t0, c0);
    ts[n] = t0;
    cs[n] = mini;
    ++n;
  }
  if (C.flags.y != 0) {
    float p0, p1;
    int pa;
    if (slab(oV, dV, C.pedestalLo.xyz, C.pedestalHi.xyz, p0, p1, pa) && pa >= 0 && p0 > 0.0) {
      vec3 normal = vec3(0.0);
      normal[pa] = dV[pa] > 0.0 ? -1.0 : 1.0;  // the entry face's outward normal
      float shade = C.light.w + (1.0 - C.light.w) * max(dot(normal, C.light.xyz), 0.0);
      ts[n] = p0;
      cs[n] = vec4(C.pedestalColor.rgb * shade, 1.0);
      ++n;
    }
  }

  // Stable insertion sort by t, then front-to-back "over".
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && ts[j - 1] > ts[j]; --j) {
      float t = ts[j];
      ts[j] = ts[j - 1];
      ts[j - 1] = t;
      vec4 c = cs[j];
      cs[j] = cs[j - 1];
      cs[j - 1] = c;
    }
  vec4 acc = vec4(0.0);
  for (int i = 0; i < n; ++i) acc += (1.0 - acc.a) * cs[i];
  outColor = clamp(acc, vec4(0.0), vec4(1.0));
}
