// The geometry of the residency sets (Residency.cpp): a level's index <->
// physical map, the sample interval of a brick, and the exact test whether a
// triangle comes within a distance of a brick's sample box. Private to scene.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/glm.hpp>

#include "scene/Check.hpp"
#include "scene/Residency.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol::residency {

using glm::dvec3;

struct LevelMap {
  glm::dmat3 m{1.0}, mInv{1.0};  // physical = origin + m * index
  dvec3 origin{0.0};
  glm::ivec3 dims{1};
  dvec3 perMm{1.0};               // index extent of a 1 mm ball along each axis: |row_a(mInv)|
  std::array<dvec3, 3> axis;      // unit columns of m
  std::array<dvec3, 3> faceN;     // unit normals of the faces of an index box (m_b × m_c)
  std::array<dvec3, 3> faceDual;  // mInv * faceN: the index-space change along faceN
  // Orthogonal axes (any rotation, not a shear): in frame coordinates
  // toFrame * p an index box is an axis-aligned box scaled by the spacing.
  bool orthogonal = false;
  glm::dmat3 toFrame{1.0};
  dvec3 spacing{1.0};

  explicit LevelMap(const SourceLevel& l) : origin(l.origin), dims(l.dims) {
    CHECK(l.dims.x > 0 && l.dims.y > 0 && l.dims.z > 0);
    m = l.direction *
        glm::dmat3(dvec3(l.spacing.x, 0, 0), dvec3(0, l.spacing.y, 0), dvec3(0, 0, l.spacing.z));
    CHECK(std::abs(glm::determinant(m)) > 0.0);
    mInv = glm::inverse(m);
    const glm::dmat3 rows = glm::transpose(mInv);
    for (int a = 0; a < 3; ++a) {
      perMm[a] = glm::length(rows[a]);
      axis[std::size_t(a)] = glm::normalize(m[a]);
      faceN[std::size_t(a)] = glm::normalize(glm::cross(m[(a + 1) % 3], m[(a + 2) % 3]));
      faceDual[std::size_t(a)] = mInv * faceN[std::size_t(a)];
      spacing[a] = glm::length(m[a]);
    }
    orthogonal = std::abs(glm::dot(axis[0], axis[1])) < 1e-12 &&
                 std::abs(glm::dot(axis[1], axis[2])) < 1e-12 &&
                 std::abs(glm::dot(axis[2], axis[0])) < 1e-12;
    toFrame = glm::transpose(glm::dmat3(axis[0], axis[1], axis[2]));
  }
  dvec3 toIndex(const dvec3& p) const { return mInv * (p - origin); }
};

// The apron, in index units, around a sample's continuous index within which
// the voxels it reads lie: the trilinear cell (floor, floor + 1) is within 1,
// the gradient's ±0.5 samples within 1.5.
inline double apronVoxels(const ResidencyParams& p) {
  return (p.gradients ? 1.5 : 1.0) + std::max(0.0, p.slackVoxels);
}

// The sample interval of brick b along one axis: a sample s reads a voxel of
// [L, U] when s ∈ [L - a, U + a], and samples lie in [0, d - 1] (clipped).
inline void sampleInterval(int b, int d, int B, double a, double slack, double& lo, double& hi) {
  const int L = b * B, U = std::min(b * B + B, d) - 1;
  lo = std::max(double(L) - a, -slack);
  hi = std::min(double(U) + a, double(d - 1) + slack);
}

// The bricks along one axis whose sample interval meets [lo, hi]; false if none.
inline bool brickRange(double lo, double hi, int d, int B, double a, double slack, int& b0,
                       int& b1) {
  if (!(lo <= hi) || hi < -slack || lo > double(d - 1) + slack) return false;
  const int g = (d + B - 1) / B;
  // L_b - a <= hi  and  U_b + a >= lo with U_b = (b + 1) B - 1 but the last.
  const double top = std::floor((hi + a) / B);
  const double bottom = std::ceil((lo - a + 1.0) / B - 1.0);
  b1 = int(std::clamp(top, 0.0, double(g - 1)));
  b0 = int(std::clamp(bottom, 0.0, double(g - 1)));
  return b0 <= b1;
}

// A parallelepiped: corner + the three edge vectors (physical, relative to
// the level's origin), with its extents in index units.
struct Box3 {
  dvec3 corner;
  std::array<dvec3, 3> edge;
  dvec3 lenIdx;  // index-space length of each edge
};

inline Box3 physicalBox(const LevelMap& lm, const dvec3& lo, const dvec3& hi) {
  Box3 q;
  q.corner = lm.m * lo;
  q.lenIdx = glm::max(hi - lo, dvec3(1e-12));
  for (int a = 0; a < 3; ++a) q.edge[std::size_t(a)] = lm.m[a] * q.lenIdx[a];
  return q;
}

struct Triangle {
  std::array<dvec3, 3> v;  // physical, relative to the level's origin
  std::array<dvec3, 3> e;  // v1 - v0, v2 - v1, v0 - v2
  dvec3 n;                 // (v1 - v0) × (v2 - v0), zero when degenerate
  dvec3 unitN{0.0};
  bool hasNormal = false;

  explicit Triangle(const std::array<dvec3, 3>& p) : v(p) {
    e = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
    n = glm::cross(e[0], -e[2]);
    const double n2 = glm::dot(n, n);
    const double scale = glm::dot(e[0], e[0]) * glm::dot(e[2], e[2]);
    hasNormal = n2 > 1e-24 * scale && n2 > 0.0;
    if (hasNormal) unitN = n / std::sqrt(n2);
  }
};

// Whether dist(T, Q) <= rho. Separating axes first (13 of them: a gap beyond
// rho on one rejects, no gap on any means they intersect); otherwise the
// closest pair of two disjoint convex polytopes is a vertex over a face or
// two edges, all of which are tried.
bool withinDistance(const Triangle& t, const Box3& q, const LevelMap& lm, double rho);

// The point of triangle abc closest to p (Ericson, 5.1.5); NaN for some
// degenerate triangles, which then accept nothing by it. Inline: the
// rasteriser calls it per brick.
inline dvec3 closestOnTriangle(const dvec3& p, const dvec3& a, const dvec3& b, const dvec3& c) {
  const dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + (vb * denom) * ab + (vc * denom) * ac;
}

}  // namespace thinvol::residency
