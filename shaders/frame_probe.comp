#version 450
// The bench's frame probe: the thin pass's own C_p code (frames.glsl) on
// given vertex frames and barycentrics, and the transformed ray r = C_p r̄
// (Eq. (7)), so that the stress test measures float32 GPU frames against the
// double reference. Inputs are what the thin pass's rasteriser hands its
// fragments (vertex frames as float attributes, interpolated in float).
#extension GL_GOOGLE_include_directive : require

layout(local_size_x = 64) in;

struct ProbeCase {
  vec4 ax, ay, an;  // vertex a's frame columns (x, y, n)
  vec4 bx, by, bn;
  vec4 cx, cy, cn;
  vec4 bary;        // xyz: barycentric weights of a, b, c
  vec4 faceNormal;  // the curved face's normal (zero if degenerate)
  vec4 rbar;        // the view direction in M_flat's basis
};

layout(set = 0, binding = 0, std430) readonly buffer Cases { ProbeCase cases[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Rays { vec4 rays[]; };
layout(push_constant) uniform Push {
  vec2 tol;  // zeroNormal, parallelTangent
  uint count;
} push;

uint gCase;
vec3 foldFaceNormal() { return cases[gCase].faceNormal.xyz; }
#include "frames.glsl"

void main() {
  gCase = gl_GlobalInvocationID.x;
  if (gCase >= push.count) return;
  ProbeCase c = cases[gCase];
  vec3 w = c.bary.xyz;
  vec3 x = w.x * c.ax.xyz + w.y * c.bx.xyz + w.z * c.cx.xyz;
  vec3 y = w.x * c.ay.xyz + w.y * c.by.xyz + w.z * c.cy.xyz;
  vec3 n = w.x * c.an.xyz + w.y * c.bn.xyz + w.z * c.cn.xyz;
  mat3 cp = interpolatedFrameOf(x, y, n, c.an.xyz, push.tol);
  rays[gCase] = vec4(normalize(cp * c.rbar.xyz), 0.0);
}
