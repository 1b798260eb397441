#version 450
// The miniature's composite pass (renderer/src/CompositePass.cpp): a
// full-screen quad, two triangles inside the viewport (lavapipe loses
// guard-band-clipped triangles in the views > 0 of a multiview pass; see
// classical.vert).
const vec2 kCorners[6] =
    vec2[](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, -1.0), vec2(1.0, 1.0),
           vec2(-1.0, 1.0));

void main() { gl_Position = vec4(kCorners[gl_VertexIndex], 0.0, 1.0); }
