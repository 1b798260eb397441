// The Archimedean spiral r(θ) = a + bθ of the scroll and battery phantoms
// (spec §6), with its exact arc length and closest points.
#pragma once

#include <glm/glm.hpp>

namespace thinvol::phantom {

class ArchimedeanSpiral {
 public:
  // θ in [theta0, theta1], increasing counter-clockwise seen from +z.
  ArchimedeanSpiral(double a, double b, double theta0, double theta1);

  double radius(double theta) const { return a_ + b_ * theta; }
  glm::dvec2 point(double theta) const;    // C(θ), about the spiral's axis
  glm::dvec2 tangent(double theta) const;  // dC/dθ
  // Unit normal T × ẑ = (T_y, -T_x): the sheet S(u, z) = (C(θ(u)), z) has
  // ∂S/∂u × ∂S/∂z along it, and it points outwards (radial part r > 0).
  glm::dvec2 normal(double theta) const;

  double theta0() const { return theta0_; }
  double theta1() const { return theta1_; }
  // Arc length from θ0, closed form: s = [r sqrt(r² + b²) + b² asinh(r / b)] / (2b),
  // ds/dθ = sqrt(r² + b²).
  double arcLength(double theta) const { return primitive(theta) - primitive(theta0_); }
  double length() const { return arcLength(theta1_); }
  double thetaAtArcLength(double u) const;  // inverse by Newton

  // The closest point on the nearest winding to q: its θ (may lie beyond
  // [θ0, θ1]; callers fade the sheet out there), arc length u and the
  // signed distance w along normal(θ).
  struct Closest {
    double theta, u, w;
  };
  Closest closest(glm::dvec2 q) const;

 private:
  double a_, b_, theta0_, theta1_;
  double primitive(double theta) const;
};

}  // namespace thinvol::phantom
