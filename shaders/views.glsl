// The views of a frame (renderer/src/ViewUniforms.hpp mirrors it): one or two
// (a stereo pair). With multiview (VK_KHR_multiview) both are drawn in one
// pass and gl_ViewIndex picks the view; a pass per view (the two-pass path)
// runs with multiview off, gl_ViewIndex = 0, and the push constant names the
// view instead. Kept apart from the passes' own uniform blocks.
#extension GL_EXT_multiview : require

struct ViewData {
  mat4 clipFrom;    // the pass's frame (thin: M_flat relative to its box centre;
                    // classical: relative to the volume centre) -> clip space
  vec4 eye;         // xyz: eye, same frame; w: 1 perspective, 0 orthographic
  vec4 forward;     // xyz: unit view direction; w: 1 / depth range (mm, classical)
  vec4 rayForward;  // perspective pixel rays: rayForward + ndcX right + ndcY up
  vec4 right;       // xyz: perspective: right * (tanR - tanL) / 2; ortho: right * w / 2
  vec4 up;          // xyz: perspective: up * (tanU - tanD) / 2; ortho: up * h / 2
  vec4 viewport;    // width, height (pixels)
};

layout(set = 0, binding = 4, std140) uniform Views { ViewData views[2]; } V;
layout(push_constant) uniform ViewSelect { int firstView; } VS;

int viewIndex() { return VS.firstView + int(gl_ViewIndex); }
