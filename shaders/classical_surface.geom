#version 450
// Classical pass, subpass 0: passes each M_curv triangle through and gives
// its fragments the triangle's corners in pixel coordinates, so the
// wireframe (RenderParams::wireframe) is drawn where a pixel centre lies
// within a fixed pixel distance of an edge, as renderClassicalCpu decides
// with Camera::project.
#extension GL_GOOGLE_include_directive : require
#include "views.glsl"

layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

layout(location = 0) in vec3 gCurved[];
layout(location = 1) in vec4 gOverlay[];

layout(location = 0) out vec3 vCurved;
layout(location = 1) out vec4 vOverlay;
// xy: corner a, zw: corner b (pixels, y down); corner c in vCornerC.
layout(location = 2) flat out vec4 vCornersAB;
// xy: corner c; z: 1 when every corner is in front of the eye (else no wire).
layout(location = 3) flat out vec3 vCornerC;

void main() {
  vec2 viewport = V.views[viewIndex()].viewport.xy;
  vec2 px[3];
  bool valid = true;
  for (int i = 0; i < 3; ++i) {
    vec4 p = gl_in[i].gl_Position;
    valid = valid && p.w > 0.0;
    px[i] = (p.xy / p.w + 1.0) * 0.5 * viewport;
  }
  for (int i = 0; i < 3; ++i) {
    gl_Position = gl_in[i].gl_Position;
    gl_PrimitiveID = gl_PrimitiveIDIn;  // the face index, for the face normals
    vCurved = gCurved[i];
    vOverlay = gOverlay[i];
    vCornersAB = vec4(px[0], px[1]);
    vCornerC = vec3(px[2], valid ? 1.0 : 0.0);
    EmitVertex();
  }
  EndPrimitive();
}
