// The views uniform block of shaders/views.glsl (std140: only vec4/mat4
// members) and how a Camera becomes one view of it, for either pass.
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "scene/Camera.hpp"

namespace thinvol::gpu {

struct ViewUniform {
  glm::mat4 clipFrom;    // the pass's frame -> clip space
  glm::vec4 eye;         // xyz: eye, same frame; w: 1 perspective, 0 orthographic
  glm::vec4 forward;     // xyz: unit view direction; w: 1 / depth range (classical)
  glm::vec4 rayForward;  // perspective pixel rays: rayForward + ndcX right + ndcY up
  glm::vec4 right;       // xyz: right * half the frustum width (tangent or mm)
  glm::vec4 up;          // xyz: up * half the frustum height
  glm::vec4 viewport;    // width, height
};
static_assert(sizeof(ViewUniform) == 64 + 6 * 16);

constexpr int kMaxViews = 2;
struct ViewsUniforms {
  std::array<ViewUniform, kMaxViews> views{};
};

// The camera of scene/Camera.cpp as a clip-space matrix for points given
// relative to `origin`, computed in double. Vulkan's clip y points down, so
// row 0 (the top, as in pixelRay) gets y = -1. Perspective: z = w/2 keeps
// every point in front of the eye inside the depth range and clips the rest;
// orthographic: z = kOrthoDepthScale * (distance in front of the eye's
// plane), clipping what lies behind that plane.
constexpr double kOrthoDepthScale = 1e-12;  // 1 / mm: the far plane at 10^12 mm
glm::mat4 clipFromOrigin(const Camera& c, const glm::dvec3& origin);

// One view of the thin pass (M_flat relative to flatOrigin) or of the
// classical pass (relative to the volume centre; range bounds the ray
// parameter t over the volume box, for the depth test on t).
ViewUniform viewUniform(const Camera& c, const glm::dvec3& origin, double range = 1.0);

}  // namespace thinvol::gpu
