#version 450
// Classical pass, subpass 0: M_curv rasterised with the frame's view
// (gl_ViewIndex under multiview), with its per-vertex overlay colour.
#extension GL_GOOGLE_include_directive : require
#include "classical_common.glsl"
#include "views.glsl"

layout(location = 0) in vec3 inCurved;  // relative to the volume centre
layout(location = 1) in vec4 inOverlay;  // premultiplied (selections, Shell::overlay)

layout(location = 0) out vec3 gCurved;
layout(location = 1) out vec4 gOverlay;

void main() {
  gl_Position = V.views[viewIndex()].clipFrom * vec4(inCurved, 1.0);
  gCurved = inCurved;
  gOverlay = inOverlay;
}
