#version 450
// Classical pass, subpass 1: bounding-box ray casting of the whole volume in
// the modes of spec §3 (renderClassicalCpu in scene/src/CpuRenderer.cpp):
// the pixel ray ∩ the voxel-centre box (∩ the crop box) gives [t0, t1]; the
// first M_curv hit from subpass 0 ends the ray, and the surface's colour
// from there (shaded, overlay, wireframe) is composited behind what the
// volume left. The view comes from views.glsl (gl_ViewIndex under multiview).
#extension GL_GOOGLE_include_directive : require
#include "classical_common.glsl"
#include "volume_sampling.glsl"
#include "march.glsl"
#include "views.glsl"

layout(input_attachment_index = 0, set = 0, binding = 3) uniform subpassInput surfaceHit;

layout(location = 0) out vec4 outColor;  // premultiplied rgba

bool finite4(vec4 c) { return !any(isnan(c)) && !any(isinf(c)); }

// The slab test against the crop box (physical axes, same frame as eye).
bool clipToCrop(vec3 o, vec3 d, inout float t0, inout float t1) {
  for (int a = 0; a < 3; ++a) {
    if (abs(d[a]) < 1e-30) {
      if (o[a] < P.cropLo[a] || o[a] > P.cropHi[a]) return false;
      continue;
    }
    float ta = (P.cropLo[a] - o[a]) / d[a], tb = (P.cropHi[a] - o[a]) / d[a];
    t0 = max(t0, min(ta, tb));
    t1 = min(t1, max(ta, tb));
  }
  return t1 > t0;
}

void main() {
  // Pixel centres in NDC, +y up, row 0 at the top (Camera::rayThrough).
  ViewData view = V.views[viewIndex()];
  float ndcX = 2.0 * gl_FragCoord.x / view.viewport.x - 1.0;
  float ndcY = 1.0 - 2.0 * gl_FragCoord.y / view.viewport.y;
  vec3 origin, dir;
  if (view.eye.w > 0.5) {
    origin = view.eye.xyz;
    dir = normalize(view.rayForward.xyz + ndcX * view.right.xyz + ndcY * view.up.xyz);
  } else {
    origin = view.eye.xyz + ndcX * view.right.xyz + ndcY * view.up.xyz;
    dir = view.forward.xyz;
  }
  Segment s;
  s.anchorIdx = mat3(P.indexFromPhysical) * origin + P.centreIndex.xyz;
  s.dirIdx = mat3(P.indexFromPhysical) * dir;
  s.dir = dir;
  s.front = 0.0;
  s.back = 0.0;
  float t0 = 0.0, t1 = 3.0e38;
  vec4 c = vec4(0.0);
  if (clipToVolume(s, t0, t1) && (P.mode.z == 0 || clipToCrop(origin, dir, t0, t1))) {
    vec4 hit = subpassLoad(surfaceHit);
    bool onSurface = P.mode.w != 0 && hit.x >= 0.0;
    float tEnd = onSurface ? clamp(hit.x, t0, t1) : t1;
    c = marchSegment(s, t0, tEnd);
    // The ray is finished (RayMarch.cpp's `opaque`): an iso hit, or DVR
    // opacity past early termination.
    bool isoMode = P.mode.x == kModeIso || P.mode.x == kModeIsoDistance;
    bool opaque = isoMode ? c.a > 0.0 : (P.mode.x == kModeDvr && c.a >= P.march.z);
    if (onSurface && !opaque) c += (1.0 - c.a) * vec4(hit.yzw, 1.0);
  }
  outColor = finite4(c) ? clamp(c, vec4(0.0), vec4(1.0)) : vec4(0.0);
  pagedFeedback();
}
