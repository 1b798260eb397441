#include "PhantomSpiral.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scene/Check.hpp"

namespace thinvol::phantom {

ArchimedeanSpiral::ArchimedeanSpiral(double a, double b, double theta0, double theta1)
    : a_(a), b_(b), theta0_(theta0), theta1_(theta1) {
  CHECK(b > 0.0 && theta1 > theta0 && radius(theta0) > 0.0);
}

glm::dvec2 ArchimedeanSpiral::point(double theta) const {
  double r = radius(theta);
  return {r * std::cos(theta), r * std::sin(theta)};
}

glm::dvec2 ArchimedeanSpiral::tangent(double theta) const {
  double r = radius(theta), c = std::cos(theta), s = std::sin(theta);
  return {b_ * c - r * s, b_ * s + r * c};
}

glm::dvec2 ArchimedeanSpiral::normal(double theta) const {
  glm::dvec2 t = tangent(theta);
  return glm::dvec2(t.y, -t.x) / glm::length(t);
}

double ArchimedeanSpiral::primitive(double theta) const {
  double r = radius(theta);
  return (r * std::sqrt(r * r + b_ * b_) + b_ * b_ * std::asinh(r / b_)) / (2.0 * b_);
}

double ArchimedeanSpiral::thetaAtArcLength(double u) const {
  // s(θ) is convex and increasing; Newton from the small-pitch estimate
  // s ≈ (r² - r0²) / (2b) converges in a few steps.
  double r0 = radius(theta0_);
  double theta = (std::sqrt(std::max(0.0, r0 * r0 + 2.0 * b_ * u)) - a_) / b_;
  for (int it = 0; it < 30; ++it) {
    double r = radius(theta);
    double step = (arcLength(theta) - u) / std::sqrt(r * r + b_ * b_);
    theta -= step;
    if (std::abs(step) < 1e-14 * std::max(1.0, std::abs(theta))) break;
  }
  return theta;
}

ArchimedeanSpiral::Closest ArchimedeanSpiral::closest(glm::dvec2 q) const {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  // Radially nearest winding: θ = φ + 2πk with r(θ) closest to |q|.
  double phi = std::atan2(q.y, q.x);
  double k = std::round(((glm::length(q) - a_) / b_ - phi) / kTwoPi);
  double theta = phi + kTwoPi * k;
  // Newton on f(θ) = (C - q) · C' = 0 (the foot of the perpendicular); the
  // pitch is small, so the radial start is already close. Steps are limited
  // so that a point near the axis cannot jump to another winding.
  for (int it = 0; it < 6; ++it) {
    double r = radius(theta), c = std::cos(theta), s = std::sin(theta);
    glm::dvec2 p(r * c, r * s), d1(b_ * c - r * s, b_ * s + r * c);
    glm::dvec2 d2(-2.0 * b_ * s - r * c, 2.0 * b_ * c - r * s);
    glm::dvec2 e = p - q;
    double f = glm::dot(e, d1), df = glm::dot(d1, d1) + glm::dot(e, d2);
    if (df <= 0.0) break;
    double step = std::clamp(f / df, -0.2, 0.2);
    theta -= step;
    if (std::abs(step) < 1e-13) break;
  }
  return {theta, arcLength(theta), glm::dot(q - point(theta), normal(theta))};
}

}  // namespace thinvol::phantom
