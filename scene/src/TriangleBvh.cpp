#include "TriangleBvh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace thinvol {

TriangleBvh::TriangleBvh(const std::vector<glm::dvec3>& positions, const std::vector<Face>& faces)
    : pos_(positions), faces_(faces) {
  order_.resize(faces.size());
  std::vector<glm::dvec3> centroids(faces.size());
  for (std::uint32_t i = 0; i < faces.size(); ++i) {
    order_[i] = i;
    centroids[i] = (pos_[faces[i][0]] + pos_[faces[i][1]] + pos_[faces[i][2]]) / 3.0;
  }
  nodes_.reserve(2 * faces.size() / 2 + 1);
  if (!faces.empty()) build(0, std::uint32_t(faces.size()), centroids);
}

std::uint32_t TriangleBvh::build(std::uint32_t first, std::uint32_t count,
                                 std::vector<glm::dvec3>& centroids) {
  std::uint32_t index = std::uint32_t(nodes_.size());
  nodes_.push_back({});
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  glm::dvec3 clo = lo, chi = hi;
  for (std::uint32_t i = first; i < first + count; ++i) {
    const Face& f = faces_[order_[i]];
    for (auto v : f) {
      lo = glm::min(lo, pos_[v]);
      hi = glm::max(hi, pos_[v]);
    }
    clo = glm::min(clo, centroids[order_[i]]);
    chi = glm::max(chi, centroids[order_[i]]);
  }
  // Pad the box a little so rays along a face plane (z = 0 for M_flat) hit it.
  glm::dvec3 pad = 1e-9 * (hi - lo) + glm::dvec3(1e-12);
  nodes_[index].lo = lo - pad;
  nodes_[index].hi = hi + pad;
  if (count <= 4) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  glm::dvec3 ext = chi - clo;
  int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
  std::uint32_t mid = first + count / 2;
  std::nth_element(
      order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
      [&](std::uint32_t a, std::uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
  std::uint32_t l = build(first, mid - first, centroids);
  std::uint32_t r = build(mid, first + count - mid, centroids);
  nodes_[index].left = l;
  nodes_[index].right = r;
  return index;
}

bool TriangleBvh::triangle(std::uint32_t fi, const Ray& ray, double tMin, double tMax,
                           TriangleHit& hit) const {
  // Möller–Trumbore, inclusive edges so that rays through shared edges and
  // the outer boundary are never lost.
  const Face& f = faces_[fi];
  const glm::dvec3 &a = pos_[f[0]], &b = pos_[f[1]], &c = pos_[f[2]];
  glm::dvec3 e1 = b - a, e2 = c - a;
  glm::dvec3 p = glm::cross(ray.direction, e2);
  double det = glm::dot(e1, p);
  double scale = glm::length(e1) * glm::length(e2);
  if (!(std::abs(det) > 1e-14 * scale)) return false;
  double inv = 1.0 / det;
  glm::dvec3 s = ray.origin - a;
  double u = glm::dot(s, p) * inv;
  const double eps = 1e-9;
  if (u < -eps || u > 1.0 + eps) return false;
  glm::dvec3 q = glm::cross(s, e1);
  double v = glm::dot(ray.direction, q) * inv;
  if (v < -eps || u + v > 1.0 + eps) return false;
  double t = glm::dot(e2, q) * inv;
  if (t < tMin || t > tMax) return false;
  u = std::clamp(u, 0.0, 1.0);
  v = std::clamp(v, 0.0, 1.0 - u);
  hit.t = t;
  hit.face = fi;
  hit.bary = glm::dvec3(1.0 - u - v, u, v);
  return true;
}

bool TriangleBvh::intersect(const Ray& ray, double tMin, double tMax, TriangleHit& hit) const {
  if (nodes_.empty()) return false;
  glm::dvec3 invD;
  for (int a = 0; a < 3; ++a)
    invD[a] =
        ray.direction[a] != 0.0 ? 1.0 / ray.direction[a] : std::numeric_limits<double>::infinity();
  std::uint32_t stack[128];
  int sp = 0;
  stack[sp++] = 0;
  bool found = false;
  while (sp > 0) {
    const Node& n = nodes_[stack[--sp]];
    // Slab test; NaN from 0 * inf is handled by the comparisons failing safe.
    double t0 = tMin, t1 = tMax;
    bool miss = false;
    for (int a = 0; a < 3 && !miss; ++a) {
      if (ray.direction[a] == 0.0) {
        if (ray.origin[a] < n.lo[a] || ray.origin[a] > n.hi[a]) miss = true;
        continue;
      }
      double ta = (n.lo[a] - ray.origin[a]) * invD[a], tb = (n.hi[a] - ray.origin[a]) * invD[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) miss = true;
    }
    if (miss) continue;
    if (n.count > 0) {
      // The nearest hit; hits at the same t (within rounding: M_flat folded
      // onto itself) go to the higher face index, whatever the tree's order,
      // as the GPU's primitive order does.
      for (std::uint32_t i = n.first; i < n.first + n.count; ++i) {
        TriangleHit h;
        if (!triangle(order_[i], ray, tMin, tMax, h)) continue;
        const double tol = 1e-9 * (1.0 + std::abs(h.t));
        if (!found || h.t < hit.t - tol || (h.t <= hit.t + tol && h.face > hit.face)) {
          hit = h;
          found = true;
          tMax = hit.t + tol;
        }
      }
    } else if (sp + 2 <= 128) {
      stack[sp++] = n.left;
      stack[sp++] = n.right;
    }
  }
  return found;
}

}  // namespace thinvol
