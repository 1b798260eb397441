// Distances between a triangle and a parallelepiped, for the residency sets;
// see ResidencyGeometry.hpp.
#include "ResidencyGeometry.hpp"

#include <algorithm>
#include <cmath>

namespace thinvol::residency {

namespace {

// Squared distance between segments p1 + s d1 and p2 + t d2, s, t ∈ [0, 1]
// (Ericson, Real-Time Collision Detection, 5.1.9).
double segmentDistance2(const dvec3& p1, const dvec3& d1, const dvec3& p2, const dvec3& d2) {
  const dvec3 r = p1 - p2;
  const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  double s = 0.0, t = 0.0;
  if (a <= 0.0 && e <= 0.0) return glm::dot(r, r);
  if (a <= 0.0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = glm::dot(d1, r);
    if (e <= 0.0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = glm::dot(d1, d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  const dvec3 d = (p1 + s * d1) - (p2 + t * d2);
  return glm::dot(d, d);
}

}  // namespace

// Whether dist(T, Q) <= rho. Separating axes first (13 of them: a gap beyond
// rho on one rejects, no gap on any means they intersect); otherwise the
// closest pair of two disjoint convex polytopes is a vertex over a face or
// two edges, all of which are tried.
bool withinDistance(const Triangle& t, const Box3& q, const LevelMap& lm, double rho) {
  const dvec3 center = q.corner + 0.5 * (q.edge[0] + q.edge[1] + q.edge[2]);
  bool separated = false;
  auto rejects = [&](const dvec3& n) {
    const double qc = glm::dot(center, n);
    const double qr = 0.5 * (std::abs(glm::dot(q.edge[0], n)) + std::abs(glm::dot(q.edge[1], n)) +
                             std::abs(glm::dot(q.edge[2], n)));
    const double p0 = glm::dot(t.v[0], n), p1 = glm::dot(t.v[1], n), p2 = glm::dot(t.v[2], n);
    const double gap =
        std::max(std::min({p0, p1, p2}) - (qc + qr), (qc - qr) - std::max({p0, p1, p2}));
    if (gap > 0.0) separated = true;
    return gap > rho * glm::length(n);
  };
  for (int a = 0; a < 3; ++a)
    if (rejects(lm.faceN[std::size_t(a)])) return false;
  if (t.hasNormal && rejects(t.unitN)) return false;
  for (int a = 0; a < 3; ++a)
    for (int k = 0; k < 3; ++k) {
      const dvec3 n = glm::cross(lm.axis[std::size_t(a)], t.e[std::size_t(k)]);
      const double n2 = glm::dot(n, n);
      if (n2 > 1e-24 * glm::dot(t.e[std::size_t(k)], t.e[std::size_t(k)]) && rejects(n))
        return false;
    }
  if (!separated) return true;

  const double r2 = rho * rho;
  // The box's vertices over the triangle's face.
  if (t.hasNormal) {
    for (int c = 0; c < 8; ++c) {
      const dvec3 p = q.corner + double(c & 1) * q.edge[0] + double((c >> 1) & 1) * q.edge[1] +
                      double((c >> 2) & 1) * q.edge[2];
      bool inside = true;
      for (int k = 0; k < 3 && inside; ++k)
        inside = glm::dot(glm::cross(t.e[std::size_t(k)], p - t.v[std::size_t(k)]), t.n) >= 0.0;
      if (!inside) continue;
      const double d = glm::dot(p - t.v[0], t.unitN);
      if (d * d <= r2) return true;
    }
  }
  // The triangle's vertices over the box's faces.
  for (const dvec3& p : t.v) {
    const dvec3 u = (lm.mInv * (p - q.corner)) / q.lenIdx;  // box coordinates, [0, 1]^3 inside
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      const dvec3 w = lm.faceDual[std::size_t(a)] / q.lenIdx;
      for (int side = 0; side < 2; ++side) {
        const double sd = glm::dot(p - q.corner - double(side) * q.edge[std::size_t(a)],
                                   lm.faceN[std::size_t(a)]);
        if (sd * sd > r2) continue;
        const double ub = u[b] - sd * w[b], uc = u[c] - sd * w[c];
        if (ub >= 0.0 && ub <= 1.0 && uc >= 0.0 && uc <= 1.0) return true;
      }
    }
  }
  // Edge against edge.
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int j = 0; j < 4; ++j) {
      const dvec3 start = q.corner + double(j & 1) * q.edge[std::size_t(b)] +
                          double(j >> 1) * q.edge[std::size_t(c)];
      for (int k = 0; k < 3; ++k)
        if (segmentDistance2(start, q.edge[std::size_t(a)], t.v[std::size_t(k)],
                             t.e[std::size_t(k)]) <= r2)
          return true;
    }
  }
  return false;
}

}  // namespace thinvol::residency
