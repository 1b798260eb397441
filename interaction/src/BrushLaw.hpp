// The brush law of spec §4 prepared once per evaluation (normalised axis,
// tan of the half-angle), so that brushWeight() and BrushIndex share one
// arithmetic and the index returns bit-identical weights.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "interaction/Brush.hpp"

namespace thinvol::interaction::detail {

struct BrushLaw {
  bool valid = false;  // false: nothing is inside (see Brush.hpp)
  bool cone = true;
  glm::dvec3 origin{0.0}, axis{0, 0, -1};
  double tanAngle = 0.0;  // cone
  double radius = 0.0;    // cylinder

  BrushLaw(const PointerRay& ray, const BrushShape& shape) {
    origin = ray.origin;
    double len = glm::length(ray.direction);
    if (!(len > 0.0) || !std::isfinite(len)) return;
    axis = ray.direction / len;
    if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin.z)) return;
    cone = shape.kind == BrushShape::Kind::Cone;
    if (cone) {
      // A half-angle of 90° or more is no cone any more (tan turns infinite,
      // then negative); zero selects nothing rather than dividing by zero.
      if (!(shape.angleDegrees > 0.0 && shape.angleDegrees < 90.0)) return;
      tanAngle = std::tan(glm::radians(shape.angleDegrees));
    } else {
      if (!(shape.radius > 0.0) || !std::isfinite(shape.radius)) return;
      radius = shape.radius;
    }
    valid = true;
  }

  // Brush radius r_a at axial depth a >= 0 (non-decreasing in a).
  double radiusAt(double a) const { return cone ? a * tanAngle : radius; }

  double weight(const glm::dvec3& p) const {
    if (!valid) return 0.0;
    glm::dvec3 q = p - origin;
    double a = glm::dot(q, axis);
    // Cone: the apex itself (a = 0) is outside, r_0 = 0 has no interior.
    // Cylinder: everything in front of the pointer's plane, a >= 0.
    if (cone ? !(a > 0.0) : !(a >= 0.0)) return 0.0;
    double ra = radiusAt(a);
    if (!(ra > 0.0)) return 0.0;  // a tiny a can underflow r_a to 0
    double rho = glm::length(q - a * axis);
    if (!(rho <= ra)) return 0.0;
    double t = rho / ra;
    // Spec §4: a Gaussian whose σ is half the radius, exp(-ρ²/(2σ²)).
    return std::exp(-2.0 * t * t);
  }
};

}  // namespace thinvol::interaction::detail
