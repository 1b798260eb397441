// Helpers shared by the flattening solvers (LSCM, ARAP) and the distortion
// measures: each curved triangle laid isometrically into its own plane.
#pragma once

#include <array>
#include <cmath>

#include <glm/glm.hpp>

namespace thinvol::flatten {

// A triangle of M_curv in 2-D coordinates of its own plane: q[0] at the
// origin, q[1] on +x, q[2] above (CCW, seen from the side M_curv's winding
// makes the front). area <= 0 marks a degenerate face.
struct LocalTriangle {
  std::array<glm::dvec2, 3> q{};
  double area = 0.0;
};

inline LocalTriangle localTriangle(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  LocalTriangle t;
  const glm::dvec3 e1 = b - a, e2 = c - a;
  const double l1 = glm::length(e1);
  const glm::dvec3 n = glm::cross(e1, e2);
  const double twice = glm::length(n);
  // Relative test: a sliver whose height is ~1e-12 of its longest edge has
  // no usable angles; the solvers skip it (the robustness policy of spec §2).
  const double longest = std::max({l1, glm::length(e2), glm::length(c - b)});
  if (!(l1 > 0.0) || !(twice > 1e-12 * longest * longest)) return t;
  const glm::dvec3 x = e1 / l1;
  const glm::dvec3 y = glm::cross(n / twice, x);
  t.q[0] = glm::dvec2(0.0);
  t.q[1] = glm::dvec2(l1, 0.0);
  t.q[2] = glm::dvec2(glm::dot(e2, x), glm::dot(e2, y));
  t.area = 0.5 * twice;
  return t;
}

// Twice the signed area of a 2-D triangle (> 0: CCW).
inline double cross2(const glm::dvec2& a, const glm::dvec2& b) {
  return a.x * b.y - a.y * b.x;
}

// Cotangent of the angle at corner i of a non-degenerate 2-D triangle.
inline double cotangent(const std::array<glm::dvec2, 3>& q, int i) {
  const glm::dvec2 u = q[(i + 1) % 3] - q[i], v = q[(i + 2) % 3] - q[i];
  return glm::dot(u, v) / std::abs(cross2(u, v));
}

}  // namespace thinvol::flatten
