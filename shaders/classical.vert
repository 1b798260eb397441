#version 450
// Classical pass, subpass 1: a full-screen quad; every pixel casts its own
// ray in the fragment stage, exactly as Camera::pixelRay. Two triangles
// inside the viewport rather than one oversized triangle: lavapipe (Mesa
// 22.3) loses guard-band-clipped triangles in the views > 0 of a multiview
// pass.
const vec2 kCorners[6] =
    vec2[](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, -1.0), vec2(1.0, 1.0),
           vec2(-1.0, 1.0));

void main() { gl_Position = vec4(kCorners[gl_VertexIndex], 0.0, 1.0); }
