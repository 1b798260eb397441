#version 450
// Classical pass, subpass 0: the first M_curv hit inside the (cropped) box
// along each pixel's ray. Writes (t of the hit, headlight shade); the depth
// test keeps the nearest, so the volume pass can end its ray there
// (depth-correct, as renderClassicalCpu's BVH hit does).
#extension GL_GOOGLE_include_directive : require
#include "classical_common.glsl"

layout(location = 0) in vec3 vCurved;

// Curved face normals (zero for degenerate faces), indexed by gl_PrimitiveID.
layout(set = 0, binding = 2, std430) readonly buffer FaceNormals { vec4 faceNormals[]; };

layout(location = 0) out vec4 outHit;  // x: t (mm), y: headlight shade

float headlightShade(vec3 n, vec3 dir) {
  float l = length(n);
  float d = l > 0.0 ? abs(dot(n / l, dir)) : 1.0;
  return 0.2 + 0.8 * d;
}

void main() {
  // A hit outside the box is not one the CPU's intersect(ray, t0, t1) sees.
  if (!insideBoxes(vCurved)) discard;
  vec3 rel = vCurved - P.eye.xyz;
  vec3 dir;
  float t;
  if (P.eye.w > 0.5) {
    t = length(rel);
    dir = rel / t;
  } else {
    // Orthographic rays start in the eye plane and run along forward.
    dir = P.forward.xyz;
    t = dot(rel, dir);
  }
  if (t < 0.0) discard;
  gl_FragDepth = clamp(t * P.forward.w, 0.0, 1.0);
  outHit = vec4(t, headlightShade(faceNormals[gl_PrimitiveID].xyz, dir), 0.0, 1.0);
}
