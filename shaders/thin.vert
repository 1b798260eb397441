#version 450
// Thin pass, vertex stage: M_flat is the proxy geometry, projected with the
// frame's view (gl_ViewIndex under multiview); everything the fragment needs
// is passed on for barycentric interpolation.
#extension GL_GOOGLE_include_directive : require
#include "thin_common.glsl"
#include "views.glsl"

layout(location = 0) in vec3 inFlat;    // relative to M_flat's box centre
layout(location = 1) in vec3 inCurved;  // relative to the volume centre
layout(location = 2) in vec3 inX;       // vertex frame C_v = {x, y, n}
layout(location = 3) in vec3 inY;
layout(location = 4) in vec3 inN;
layout(location = 5) in vec3 inLengths;  // front, back, offset
layout(location = 6) in vec4 inOverlay;

layout(location = 0) out vec3 vFlat;
layout(location = 1) out vec3 vCurved;
layout(location = 2) out vec3 vX;
layout(location = 3) out vec3 vY;
layout(location = 4) out vec3 vN;
layout(location = 5) out vec3 vLengths;
layout(location = 6) out vec4 vOverlay;
// The provoking (first) vertex's normal: the last resort of the fold fallback.
layout(location = 7) flat out vec3 vN0;

void main() {
  gl_Position = V.views[viewIndex()].clipFrom * vec4(inFlat, 1.0);
  vFlat = inFlat;
  vCurved = inCurved;
  vX = inX;
  vY = inY;
  vN = inN;
  vLengths = inLengths;
  vOverlay = inOverlay;
  vN0 = inN;
}
