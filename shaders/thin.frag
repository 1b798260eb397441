#version 450
// Thin pass, fragment stage (paper Sect. 5.1): the interpolated frame C_p,
// the transformed ray r = C_p r̄ (Eq. (7)), the segment [offset - front,
// offset + back] along it through the curved point (Eq. (8)), clipped to the
// volume and marched.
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
layout(location = 5) in vec3 vLengths;  // front, back, offset
layout(location = 6) in vec4 vOverlay;
layout(location = 7) flat in vec3 vN0;

// Curved face normals (zero for degenerate faces), indexed by gl_PrimitiveID.
layout(set = 0, binding = 2, std430) readonly buffer FaceNormals { vec4 faceNormals[]; };

layout(location = 0) out vec4 outColor;  // premultiplied rgba

// C_p with the fallbacks of spec §2, in frames.glsl (shared with the bench's
// frame probe); a fold falls back to the curved face normal by gl_PrimitiveID.
vec3 foldFaceNormal() { return faceNormals[gl_PrimitiveID].xyz; }
#include "frames.glsl"

mat3 interpolatedFrame() { return interpolatedFrameOf(vX, vY, vN, vN0, P.tol.xy); }

bool finite4(vec4 c) { return !any(isnan(c)) && !any(isinf(c)); }

void main() {
  mat3 cp = interpolatedFrame();
  // r̄: the view direction in M_flat's (= world) basis.
  ViewData view = V.views[viewIndex()];
  vec3 rbar = view.eye.w > 0.5 ? normalize(vFlat - view.eye.xyz) : view.forward.xyz;
  vec3 r = normalize(cp * rbar);  // Eq. (7)

  Segment s;
  float k = thicknessScale(dot(r, cp[2]));  // --constant-thickness, else 1
  // Eq. (8): ℓ⁻ = offset - front, ℓ⁺ = offset + back, i.e. [-front, back]
  // around the offset point p + offset r (renderThinCpu alike).
  s.anchorIdx = mat3(P.indexFromPhysical) * (vCurved + (vLengths.z * k) * r) + P.originIndex.xyz;
  s.dirIdx = mat3(P.indexFromPhysical) * r;
  s.dir = r;
  s.front = max(0.0, vLengths.x * k);
  s.back = max(0.0, vLengths.y * k);
  float t0 = -s.front, t1 = s.back;
  vec4 c = vec4(0.0);
  if (clipToVolume(s, t0, t1)) c = marchSegment(s, t0, t1);
  // The per-vertex overlay, composited over the rendered colour.
  c = vOverlay + (1.0 - vOverlay.a) * c;
  // Never let a NaN reach an image: transparent black instead.
  outColor = finite4(c) ? clamp(c, vec4(0.0), vec4(1.0)) : vec4(0.0);
  pagedFeedback();
}
