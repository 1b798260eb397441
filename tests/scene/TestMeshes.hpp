// Small analytic meshes for the scene tests.
#pragma once

#include <cmath>
#include <functional>
#include <random>

#include "scene/Mesh.hpp"

namespace thinvol::test {

enum class Diagonal { Forward, Backward, Alternating };

// A flat grid of (nu+1) x (nv+1) vertices over [0, lu] x [0, lv] in z = 0,
// faces CCW seen from +z; M_curv = map(u, v).
inline MeshPair gridPair(int nu, int nv, double lu, double lv,
                         const std::function<glm::dvec3(double, double)>& map,
                         Diagonal diag = Diagonal::Forward) {
  MeshPair m;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      double u = lu * i / nu, v = lv * j / nv;
      m.flat.emplace_back(u, v, 0.0);
      m.curved.push_back(map(u, v));
    }
  auto id = [&](int i, int j) { return std::uint32_t(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      std::uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      bool forward =
          diag == Diagonal::Forward || (diag == Diagonal::Alternating && (i + j) % 2 == 0);
      if (forward) {
        m.faces.push_back({a, b, c});
        m.faces.push_back({a, c, d});
      } else {
        m.faces.push_back({a, b, d});
        m.faces.push_back({b, c, d});
      }
    }
  return m;
}

// A random rotation matrix (uniform enough for property tests).
inline glm::dmat3 randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  // One draw per statement: the order of a constructor's arguments is
  // unspecified (GCC and clang differ), the rotation must not be.
  glm::dvec3 a, b;
  for (int i = 0; i < 3; ++i) a[i] = n(rng);
  for (int i = 0; i < 3; ++i) b[i] = n(rng);
  glm::dvec3 x = glm::normalize(a);
  glm::dvec3 y = glm::normalize(b - glm::dot(b, x) * x);
  return glm::dmat3(x, y, glm::cross(x, y));
}

// Angle between two directions in radians, robust near 0.
inline double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

}  // namespace thinvol::test
