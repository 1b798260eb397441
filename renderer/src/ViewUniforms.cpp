#include "ViewUniforms.hpp"

namespace thinvol::gpu {

glm::mat4 clipFromOrigin(const Camera& c, const glm::dvec3& origin) {
  const glm::dvec3 forward = c.forward();
  const glm::dvec3 right = c.right();
  const glm::dvec3 up = c.trueUp();
  const glm::dvec3 rel = origin - c.eye;  // the eye-relative offset of the origin
  glm::dvec3 rx, ry;
  glm::dvec4 rw(0.0);
  if (c.kind == Camera::Kind::Orthographic) {
    rx = right * (2.0 / c.orthoWidth);
    ry = -up * (2.0 / c.orthoHeight);
    rw = glm::dvec4(0.0, 0.0, 0.0, 1.0);
  } else {
    // ndc = (tangent - centre) / half-extent, per axis; symmetric: tangent / tanX.
    const FrustumTangents f = c.frustum();
    const double cx = 0.5 * (f.right + f.left), sx = 0.5 * (f.right - f.left);
    const double cy = 0.5 * (f.up + f.down), sy = 0.5 * (f.up - f.down);
    rx = (right - cx * forward) / sx;
    ry = -(up - cy * forward) / sy;
    rw = glm::dvec4(forward, glm::dot(rel, forward));
  }
  glm::dvec4 row0(rx, glm::dot(rel, rx));
  glm::dvec4 row1(ry, glm::dot(rel, ry));
  glm::dvec4 row3 = rw;
  glm::dvec4 row2 = 0.5 * row3;
  // Orthographic: z grows with the distance in front of the eye's plane, so
  // that what lies behind it (z < 0) is clipped, as the CPU's rays start on
  // that plane; the far plane is 10^12 mm away. (Perspective:
  // w > 0 is the near plane.) No pass depth-tests this z.
  if (c.kind == Camera::Kind::Orthographic)
    row2 = kOrthoDepthScale * glm::dvec4(forward, glm::dot(rel, forward));
  glm::dmat4 m = glm::transpose(glm::dmat4(row0, row1, row2, row3));
  return glm::mat4(m);
}

ViewUniform viewUniform(const Camera& c, const glm::dvec3& origin, double range) {
  const glm::dvec3 forward = c.forward();
  const glm::dvec3 right = c.right();
  const glm::dvec3 up = c.trueUp();
  const bool perspective = c.kind == Camera::Kind::Perspective;
  ViewUniform v{};
  v.clipFrom = clipFromOrigin(c, origin);
  v.eye = glm::vec4(glm::vec3(c.eye - origin), perspective ? 1.0f : 0.0f);
  v.forward = glm::vec4(glm::vec3(forward), float(1.0 / range));
  if (perspective) {
    const FrustumTangents f = c.frustum();
    const double cx = 0.5 * (f.right + f.left), sx = 0.5 * (f.right - f.left);
    const double cy = 0.5 * (f.up + f.down), sy = 0.5 * (f.up - f.down);
    v.rayForward = glm::vec4(glm::vec3(forward + cx * right + cy * up), 0.0f);
    v.right = glm::vec4(glm::vec3(right * sx), 0.0f);
    v.up = glm::vec4(glm::vec3(up * sy), 0.0f);
  } else {
    v.rayForward = glm::vec4(glm::vec3(forward), 0.0f);
    v.right = glm::vec4(glm::vec3(right * (0.5 * c.orthoWidth)), 0.0f);
    v.up = glm::vec4(glm::vec3(up * (0.5 * c.orthoHeight)), 0.0f);
  }
  v.viewport = glm::vec4(float(c.width), float(c.height), 0.0f, 0.0f);
  return v;
}

}  // namespace thinvol::gpu
