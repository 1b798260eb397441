#version 450
// Classical pass, subpass 0: the first M_curv hit inside the (cropped) box
// along each pixel's ray. Writes (t of the hit, the surface's colour): the
// headlight-shaded base colour, the per-vertex overlay over it, the
// wireframe over both. The depth test keeps the nearest, so the volume pass
// can end its ray there (depth-correct, as renderClassicalCpu's BVH hit does).
#extension GL_GOOGLE_include_directive : require
#include "classical_common.glsl"
#include "views.glsl"

layout(location = 0) in vec3 vCurved;
layout(location = 1) in vec4 vOverlay;
layout(location = 2) flat in vec4 vCornersAB;
layout(location = 3) flat in vec3 vCornerC;

// Curved face normals (zero for degenerate faces), indexed by gl_PrimitiveID.
layout(set = 0, binding = 2, std430) readonly buffer FaceNormals { vec4 faceNormals[]; };

layout(location = 0) out vec4 outHit;  // x: t (mm), yzw: the surface's rgb

// The wireframe: pixels whose centre is within this many pixels of an edge,
// in this colour (kWire* in scene/src/CpuRenderer.cpp).
const float kWireHalfWidthPx = 0.75;
const vec3 kWireColor = vec3(0.1, 0.1, 0.1);

float headlightShade(vec3 n, vec3 dir) {
  float l = length(n);
  float d = l > 0.0 ? abs(dot(n / l, dir)) : 1.0;
  return 0.2 + 0.8 * d;
}

// Distance (pixels) from p to the line through a and b; far for a point edge.
float lineDistance(vec2 p, vec2 a, vec2 b) {
  vec2 e = b - a;
  float l = length(e);
  return l > 0.0 ? abs(e.x * (p.y - a.y) - e.y * (p.x - a.x)) / l : 1e30;
}

void main() {
  // A hit outside the box is not one the CPU's intersect(ray, t0, t1) sees.
  if (!insideBoxes(vCurved)) discard;
  ViewData view = V.views[viewIndex()];
  vec3 rel = vCurved - view.eye.xyz;
  vec3 dir;
  float t;
  if (view.eye.w > 0.5) {
    t = length(rel);
    dir = rel / t;
  } else {
    // Orthographic rays start in the eye plane and run along forward.
    dir = view.forward.xyz;
    t = dot(rel, dir);
  }
  if (t < 0.0) discard;
  gl_FragDepth = clamp(t * view.forward.w, 0.0, 1.0);
  vec3 rgb = P.surfaceColor.rgb * headlightShade(faceNormals[gl_PrimitiveID].xyz, dir);
  rgb = vOverlay.rgb + (1.0 - vOverlay.a) * rgb;
  if (P.surfaceColor.w > 0.5 && vCornerC.z > 0.5) {
    vec2 p = gl_FragCoord.xy;
    vec2 a = vCornersAB.xy, b = vCornersAB.zw, c = vCornerC.xy;
    float d = min(lineDistance(p, a, b), min(lineDistance(p, b, c), lineDistance(p, c, a)));
    if (d <= kWireHalfWidthPx) rgb = kWireColor;
  }
  outHit = vec4(t, rgb);
}
