#version 450
// Classical pass, subpass 0: M_curv rasterised with the classical camera.
#extension GL_GOOGLE_include_directive : require
#include "classical_common.glsl"

layout(location = 0) in vec3 inCurved;  // relative to the volume centre

layout(location = 0) out vec3 vCurved;

void main() {
  gl_Position = P.clipFromVolume * vec4(inCurved, 1.0);
  vCurved = inCurved;
}
