#version 450
// Thin pass, fragment stage (paper Sect. 5.1): the interpolated frame C_p,
// the transformed ray r = C_p r̄ (Eq. (7)), the segment [-front, back] along
// it through the curved point (Eq. (8)), clipped to the volume and marched.
// Mirrors renderThinCpu in scene/src/CpuRenderer.cpp.
#extension GL_GOOGLE_include_directive : require
#include "thin_common.glsl"
#include "volume_sampling.glsl"
#include "march.glsl"
#include "views.glsl"

layout(location = 0) in vec3 vFlat;
layout(location = 1) in vec3 vCurved;
layout(location = 2) in vec3 vX;
layout(location = 3) in vec3 vY;
layout(location = 4) in vec3 vN;
layout(location = 5) in vec2 vFrontBack;
layout(location = 6) in vec4 vOverlay;
layout(location = 7) flat in vec3 vN0;

// Curved face normals (zero for degenerate faces), indexed by gl_PrimitiveID.
layout(set = 0, binding = 2, std430) readonly buffer FaceNormals { vec4 faceNormals[]; };

layout(location = 0) out vec4 outColor;  // premultiplied rgba

vec3 anyPerpendicular(vec3 n) {
  vec3 axis = abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
  return normalize(axis - dot(axis, n) * n);
}

// C_p: the interpolated vertex bases, re-orthonormalised (n first, then x,
// y = n × x), with the fallbacks of spec §2 (interpolateFrame in Frames.cpp).
mat3 interpolatedFrame() {
  vec3 fn;
  float ln = length(vN);
  if (ln > P.tol.x) {
    fn = vN / ln;
  } else {
    // Normals of a sharp fold cancel: the curved triangle's own normal.
    vec3 f = faceNormals[gl_PrimitiveID].xyz;
    float lf = length(f);
    fn = lf > 0.0 ? f / lf : vN0;
  }
  vec3 xp = vX - dot(vX, fn) * fn;
  float lx = length(xp);
  vec3 fx;
  if (lx > P.tol.y) {
    fx = xp / lx;
  } else {
    vec3 yp = vY - dot(vY, fn) * fn;
    float ly = length(yp);
    fx = ly > P.tol.y ? normalize(cross(yp / ly, fn)) : anyPerpendicular(fn);
  }
  return mat3(fx, cross(fn, fx), fn);
}

bool finite4(vec4 c) { return !any(isnan(c)) && !any(isinf(c)); }

void main() {
  mat3 cp = interpolatedFrame();
  // r̄: the view direction in M_flat's (= world) basis.
  ViewData view = V.views[viewIndex()];
  vec3 rbar = view.eye.w > 0.5 ? normalize(vFlat - view.eye.xyz) : view.forward.xyz;
  vec3 r = normalize(cp * rbar);  // Eq. (7)

  Segment s;
  s.anchorIdx = mat3(P.indexFromPhysical) * vCurved + P.originIndex.xyz;
  s.dirIdx = mat3(P.indexFromPhysical) * r;
  s.dir = r;
  float k = thicknessScale(dot(r, cp[2]));  // --constant-thickness, else 1
  s.front = max(0.0, vFrontBack.x * k);
  s.back = max(0.0, vFrontBack.y * k);
  float t0 = -s.front, t1 = s.back;  // Eq. (8): ℓ⁻ = -front, ℓ⁺ = back
  vec4 c = vec4(0.0);
  if (clipToVolume(s, t0, t1)) c = marchSegment(s, t0, t1);
  // The per-vertex overlay, composited over the rendered colour.
  c = vOverlay + (1.0 - vOverlay.a) * c;
  // Never let a NaN reach an image: transparent black instead.
  outColor = finite4(c) ? clamp(c, vec4(0.0), vec4(1.0)) : vec4(0.0);
}
