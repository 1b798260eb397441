#include "scene/Camera.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "scene/Check.hpp"

namespace thinvol {

Ray Camera::pixelRay(int i, int j) const {
  return rayThrough(i + 0.5, j + 0.5);
}

Ray Camera::rayThrough(double x, double y) const {
  glm::dvec3 forward = glm::normalize(target - eye);
  glm::dvec3 right = glm::normalize(glm::cross(forward, up));
  glm::dvec3 trueUp = glm::cross(right, forward);
  // Pixel centres in normalised device coordinates, +y up, row 0 at the top.
  double ndcX = 2.0 * x / width - 1.0;
  double ndcY = 1.0 - 2.0 * y / height;
  if (kind == Kind::Orthographic) {
    glm::dvec3 origin =
        eye + right * (0.5 * ndcX * orthoWidth) + trueUp * (0.5 * ndcY * orthoHeight);
    return {origin, forward};
  }
  if (fov) {
    // The asymmetric frustum: ndc -1..1 spans [left, right] x [down, up].
    const FrustumTangents f = frustum();
    const double tx = f.left + 0.5 * (ndcX + 1.0) * (f.right - f.left);
    const double ty = f.down + 0.5 * (ndcY + 1.0) * (f.up - f.down);
    return {eye, glm::normalize(forward + right * tx + trueUp * ty)};
  }
  double tanY = std::tan(0.5 * glm::radians(fovYDegrees));
  double tanX = tanY * double(width) / double(height);
  return {eye, glm::normalize(forward + right * (ndcX * tanX) + trueUp * (ndcY * tanY))};
}

glm::dvec2 Camera::project(const glm::dvec3& p) const {
  // The same basis as pixelRay, then its NDC mapping solved for (i + 0.5).
  glm::dvec3 forward = glm::normalize(target - eye);
  glm::dvec3 right = glm::normalize(glm::cross(forward, up));
  glm::dvec3 trueUp = glm::cross(right, forward);
  glm::dvec3 rel = p - eye;
  double ndcX = 0.0, ndcY = 0.0;
  if (kind == Kind::Orthographic) {
    ndcX = 2.0 * glm::dot(rel, right) / orthoWidth;
    ndcY = 2.0 * glm::dot(rel, trueUp) / orthoHeight;
  } else {
    double depth = glm::dot(rel, forward);
    if (!(depth > 0.0)) return glm::dvec2(std::numeric_limits<double>::quiet_NaN());
    if (fov) {
      const FrustumTangents f = frustum();
      ndcX = 2.0 * (glm::dot(rel, right) / depth - f.left) / (f.right - f.left) - 1.0;
      ndcY = 2.0 * (glm::dot(rel, trueUp) / depth - f.down) / (f.up - f.down) - 1.0;
    } else {
      double tanY = std::tan(0.5 * glm::radians(fovYDegrees));
      double tanX = tanY * double(width) / double(height);
      ndcX = glm::dot(rel, right) / (depth * tanX);
      ndcY = glm::dot(rel, trueUp) / (depth * tanY);
    }
  }
  return {0.5 * (ndcX + 1.0) * width, 0.5 * (1.0 - ndcY) * height};
}

glm::dvec3 Camera::forward() const {
  return glm::normalize(target - eye);
}

glm::dvec3 Camera::right() const {
  return glm::normalize(glm::cross(forward(), up));
}

glm::dvec3 Camera::trueUp() const {
  return glm::cross(right(), forward());
}

Camera Camera::transformed(const glm::dmat4& T_to_from) const {
  const glm::dmat3 linear(T_to_from);
  const double scale = glm::length(linear[0]);
  CHECK_MSG(scale > 0.0 && glm::determinant(linear) > 0.0,
            "Camera::transformed needs a similarity without reflection");
  Camera c = *this;
  c.eye = glm::dvec3(T_to_from * glm::dvec4(eye, 1.0));
  c.target = glm::dvec3(T_to_from * glm::dvec4(target, 1.0));
  c.up = linear * up / scale;
  c.orthoWidth = orthoWidth * scale;
  c.orthoHeight = orthoHeight * scale;
  return c;
}

FrustumTangents Camera::frustum() const {
  if (fov)
    return {std::tan(fov->angleLeft), std::tan(fov->angleRight), std::tan(fov->angleDown),
            std::tan(fov->angleUp)};
  const double tanY = std::tan(0.5 * glm::radians(fovYDegrees));
  const double tanX = tanY * double(width) / double(height);
  return {-tanX, tanX, -tanY, tanY};
}

Camera Camera::shifted(double offset) const {
  Camera c = *this;
  const glm::dvec3 d = right() * offset;
  c.eye += d;
  c.target += d;
  return c;
}

Camera Camera::fromPose(const glm::dvec3& position, const glm::dquat& orientation,
                        const FovAngles& fov, int width, int height) {
  CHECK(width > 0 && height > 0);
  CHECK(fov.angleRight > fov.angleLeft && fov.angleUp > fov.angleDown);
  Camera c;
  c.kind = Kind::Perspective;
  c.width = width;
  c.height = height;
  c.eye = position;
  c.target = position + orientation * glm::dvec3(0.0, 0.0, -1.0);
  c.up = orientation * glm::dvec3(0.0, 1.0, 0.0);
  c.fov = fov;
  return c;
}

Camera Camera::fit(const glm::dvec3& lo, const glm::dvec3& hi, int width, int height) {
  CHECK(width > 0 && height > 0);
  Camera c;
  c.kind = Kind::Orthographic;
  c.width = width;
  c.height = height;
  glm::dvec3 centre = 0.5 * (lo + hi);
  double extent = std::max(hi.x - lo.x, hi.y - lo.y);
  c.target = glm::dvec3(centre.x, centre.y, 0.0);
  c.eye = glm::dvec3(centre.x, centre.y, hi.z + extent + 1.0);
  c.up = glm::dvec3(0, 1, 0);
  c.orthoWidth = hi.x - lo.x;
  c.orthoHeight = hi.y - lo.y;
  return c;
}

Camera Camera::fitUp(const std::vector<glm::dvec3>& points, const glm::dvec2& up, int width,
                     int height) {
  CHECK(width > 0 && height >= 0 && !points.empty());
  const glm::dvec2 u = glm::normalize(up), rgt(u.y, -u.x);
  double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300, zMax = -1e300;
  for (const glm::dvec3& p : points) {
    const double a = glm::dot(glm::dvec2(p), rgt), b = glm::dot(glm::dvec2(p), u);
    a0 = std::min(a0, a);
    a1 = std::max(a1, a);
    b0 = std::min(b0, b);
    b1 = std::max(b1, b);
    zMax = std::max(zMax, p.z);
  }
  // The framing of fit() in the turned axes: fit(lo, hi) of the turned box.
  const glm::dvec3 lo(a0, b0, 0.0), hi(a1, b1, zMax);
  Camera c = fit(lo, hi, width, height > 0 ? height : fitHeight(lo, hi, width));
  const glm::dvec2 centre = 0.5 * (a0 + a1) * rgt + 0.5 * (b0 + b1) * u;
  c.target = glm::dvec3(centre, 0.0);
  c.eye = glm::dvec3(centre, c.eye.z);
  c.up = glm::dvec3(u, 0.0);
  return c;
}

int Camera::fitHeight(const glm::dvec3& lo, const glm::dvec3& hi, int width) {
  double w = hi.x - lo.x, h = hi.y - lo.y;
  if (!(w > 0.0)) return std::max(1, width);
  return std::max(1, int(std::lround(width * h / w)));
}

}  // namespace thinvol
