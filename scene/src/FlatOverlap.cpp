// M_flat overlapping itself: a uniform grid of face boxes, each candidate
// pair tested once (in the cell holding the larger of their boxes' lower
// corners) with the separating-axis test on the six edge normals.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "scene/Mesh.hpp"

namespace thinvol {

namespace {

struct Tri {
  glm::dvec2 p[3];
  glm::dvec2 lo, hi;
};

// Projections of both triangles on the normal of each edge overlap by more
// than eps (relative to the triangles' size): the interiors intersect.
bool interiorsOverlap(const Tri& a, const Tri& b, double eps) {
  for (const Tri* t : {&a, &b})
    for (int e = 0; e < 3; ++e) {
      const glm::dvec2 d = t->p[(e + 1) % 3] - t->p[e];
      const glm::dvec2 n(-d.y, d.x);
      const double len = glm::length(n);
      if (!(len > 0.0)) return false;  // a degenerate face has no interior
      double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
      for (int k = 0; k < 3; ++k) {
        const double x = glm::dot(a.p[k], n) / len, y = glm::dot(b.p[k], n) / len;
        a0 = std::min(a0, x);
        a1 = std::max(a1, x);
        b0 = std::min(b0, y);
        b1 = std::max(b1, y);
      }
      if (std::min(a1, b1) - std::max(a0, b0) <= eps) return false;
    }
  return true;
}

}  // namespace

FlatOverlap flatOverlaps(const MeshPair& mesh, std::uint64_t maxPairs) {
  FlatOverlap out;
  const std::size_t n = mesh.faces.size();
  if (n < 2) return out;
  std::vector<Tri> tris(n);
  glm::dvec2 lo(1e300), hi(-1e300);
  double edge = 0.0;
  for (std::size_t f = 0; f < n; ++f) {
    Tri& t = tris[f];
    for (int k = 0; k < 3; ++k) t.p[k] = glm::dvec2(mesh.flat[mesh.faces[f][k]]);
    t.lo = glm::min(glm::min(t.p[0], t.p[1]), t.p[2]);
    t.hi = glm::max(glm::max(t.p[0], t.p[1]), t.p[2]);
    lo = glm::min(lo, t.lo);
    hi = glm::max(hi, t.hi);
    edge += std::max(t.hi.x - t.lo.x, t.hi.y - t.lo.y);
  }
  edge = std::max(edge / double(n), 1e-12);
  const double eps = 1e-9 * edge;
  // About one face per cell, at most 2048 cells a side.
  const glm::dvec2 ext = glm::max(hi - lo, glm::dvec2(edge));
  const int gx = std::clamp(int(ext.x / edge) + 1, 1, 2048), gy = std::clamp(int(ext.y / edge) + 1, 1, 2048);
  auto cell = [&](const glm::dvec2& p) {
    const int x = std::clamp(int((p.x - lo.x) / ext.x * gx), 0, gx - 1);
    const int y = std::clamp(int((p.y - lo.y) / ext.y * gy), 0, gy - 1);
    return glm::ivec2(x, y);
  };
  std::vector<std::vector<std::uint32_t>> grid(std::size_t(gx) * std::size_t(gy));
  for (std::size_t f = 0; f < n; ++f) {
    const glm::ivec2 a = cell(tris[f].lo), b = cell(tris[f].hi);
    for (int y = a.y; y <= b.y; ++y)
      for (int x = a.x; x <= b.x; ++x) grid[std::size_t(y) * gx + x].push_back(std::uint32_t(f));
  }
  std::vector<std::uint8_t> involved(n, 0);
  for (int y = 0; y < gy && !out.capped; ++y)
    for (int x = 0; x < gx && !out.capped; ++x) {
      const auto& list = grid[std::size_t(y) * gx + x];
      for (std::size_t i = 0; i < list.size() && !out.capped; ++i)
        for (std::size_t j = i + 1; j < list.size(); ++j) {
          const Tri &a = tris[list[i]], &b = tris[list[j]];
          if (a.lo.x > b.hi.x || b.lo.x > a.hi.x || a.lo.y > b.hi.y || b.lo.y > a.hi.y) continue;
          // Each pair once: in the cell of the larger lower corner.
          if (cell(glm::max(a.lo, b.lo)) != glm::ivec2(x, y)) continue;
          if (!interiorsOverlap(a, b, eps)) continue;
          ++out.pairs;
          involved[list[i]] = involved[list[j]] = 1;
          if (out.pairs >= maxPairs) {
            out.capped = true;
            break;
          }
        }
    }
  out.faces = std::uint64_t(std::count(involved.begin(), involved.end(), std::uint8_t(1)));
  return out;
}

}  // namespace thinvol
