// The cone / cylinder brush of spec §4 (paper Sect. 5.2) and its k-d tree
// over M_flat. The index only narrows the candidates; every candidate goes
// through the same BrushLaw::weight as brushWeight(), so the result is the
// brute-force result exactly, not an approximation of it.
#include "interaction/Brush.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <nanoflann.hpp>

#include "BrushLaw.hpp"
#include "PointCloud.hpp"
#include "scene/Check.hpp"

namespace thinvol::interaction {

using detail::BrushLaw;

double brushWeight(const PointerRay& ray, const BrushShape& shape, const glm::dvec3& p) {
  return BrushLaw(ray, shape).weight(p);
}

namespace {

// A 2-D tree over the flat vertices' (x, y): M_flat lies in z = 0 (spec §2);
// z still enters the exact law and the depth bounds below.
using FlatCloud = PointCloud;
using FlatTree = PointTree<2>;

// A nanoflann result set that only collects indices (no distances, no
// sorting): the exact law decides afterwards.
class IndexCollector {
 public:
  IndexCollector(double radiusSquared, std::vector<std::uint32_t>& out)
      : radiusSquared_(radiusSquared), out_(out) {}
  bool full() const { return true; }
  double worstDist() const { return radiusSquared_; }
  bool addPoint(double distSquared, std::uint32_t index) {
    if (distSquared <= radiusSquared_) out_.push_back(index);
    return true;
  }

 private:
  double radiusSquared_;
  std::vector<std::uint32_t>& out_;
};

// Constraint k a >= c (or k a <= c) on the depth a, intersected into
// [lo, hi]. A k so small that its sign is not trustworthy after rounding
// constrains nothing (conservative).
void constrainDepth(double k, double c, bool atLeast, double kScale, double& lo, double& hi) {
  if (!(std::abs(k) > 1e-6 * kScale)) return;
  double bound = c / k;
  bool lower = atLeast == (k > 0.0);  // dividing by k < 0 flips the inequality
  if (lower)
    lo = std::max(lo, bound);
  else
    hi = std::min(hi, bound);
}

}  // namespace

struct BrushIndex::Impl {
  FlatCloud cloud;
  std::unique_ptr<FlatTree> tree;
  glm::dvec3 lo{0.0}, hi{0.0};  // bounding box of the vertices
};

BrushIndex::BrushIndex(const std::vector<glm::dvec3>& flatVertices) : impl_(new Impl) {
  CHECK(flatVertices.size() < std::size_t(std::numeric_limits<std::uint32_t>::max()));
  impl_->cloud.points = flatVertices;
  impl_->lo = glm::dvec3(std::numeric_limits<double>::infinity());
  impl_->hi = -impl_->lo;
  for (const auto& p : flatVertices) {
    // Mesh validation guarantees finite coordinates (spec §2); a NaN would
    // corrupt the tree's splits.
    CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    impl_->lo = glm::min(impl_->lo, p);
    impl_->hi = glm::max(impl_->hi, p);
  }
  if (!flatVertices.empty()) {
    impl_->tree =
        std::make_unique<FlatTree>(2, impl_->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    impl_->tree->buildIndex();
  }
}

BrushIndex::~BrushIndex() = default;

std::size_t BrushIndex::vertexCount() const {
  return impl_->cloud.points.size();
}

std::vector<VertexWeight> BrushIndex::evaluateBruteForce(const PointerRay& ray,
                                                         const BrushShape& shape) const {
  BrushLaw law(ray, shape);
  std::vector<VertexWeight> out;
  if (!law.valid) return out;
  const auto& pts = impl_->cloud.points;
  for (std::uint32_t i = 0; i < pts.size(); ++i) {
    double w = law.weight(pts[i]);
    if (w > 0.0) out.push_back({i, w});
  }
  return out;
}

std::vector<VertexWeight> BrushIndex::evaluate(const PointerRay& ray,
                                               const BrushShape& shape) const {
  BrushLaw law(ray, shape);
  const auto& pts = impl_->cloud.points;
  if (!law.valid || pts.empty()) return {};
  const glm::dvec3 o = law.origin, d = law.axis, lo = impl_->lo, hi = impl_->hi;

  // Margins against rounding, far above double precision and far below any
  // brush size, so that the candidate set always contains the exact set.
  const double scale = glm::length(hi - lo) + glm::length(o) + glm::length(lo) + glm::length(hi);
  const double margin = 1e-9 * scale + std::numeric_limits<double>::min();
  const double rel = 1e-6;

  // Depth range that can hold inside vertices. (1) The axial depth of a
  // vertex is linear in its position, so over the bounding box it lies in
  // centre ± the box's half extent projected on the axis.
  glm::dvec3 c = 0.5 * (lo + hi) - o, h = 0.5 * (hi - lo);
  double ac = glm::dot(c, d);
  double ah = h.x * std::abs(d.x) + h.y * std::abs(d.y) + h.z * std::abs(d.z);
  double aLo = std::max(0.0, ac - ah), aHi = ac + ah;
  // (2) The brush at depth a reaches z in a d.z ± r_a·sqrt(1 - d.z²) around
  // o.z (the largest z-component of a unit vector normal to d); it must meet
  // the vertices' z-range [lo.z, hi.z]. For the flat panel seen from above,
  // this keeps only the depths where the cone crosses z = 0.
  double sp = std::sqrt(std::max(0.0, 1.0 - d.z * d.z));
  if (law.cone) {
    double t = law.tanAngle, kScale = 1.0 + t;
    constrainDepth(d.z + t * sp, lo.z - o.z, true, kScale, aLo, aHi);
    constrainDepth(d.z - t * sp, hi.z - o.z, false, kScale, aLo, aHi);
  } else {
    double rs = law.radius * sp;
    constrainDepth(d.z, lo.z - o.z - rs, true, 1.0, aLo, aHi);
    constrainDepth(d.z, hi.z - o.z + rs, false, 1.0, aLo, aHi);
  }
  aLo = std::max(0.0, aLo - rel * std::abs(aLo) - margin);
  aHi = aHi + rel * std::abs(aHi) + margin;
  if (!(aLo <= aHi)) return {};

  // Cover the xy-shadow of the brush between aLo and aHi by circles: the
  // piece [a0, a1] of the brush lies within r_a1 of its axis segment, whose xy
  // projection has length (a1 - a0)|d.xy| (projection shortens distances).
  // Pieces about as long as the brush is wide keep an oblique or grazing
  // pointer's candidates close to its elliptic or wedge-shaped footprint.
  const double dxy = std::sqrt(d.x * d.x + d.y * d.y);
  const double projected = (aHi - aLo) * dxy, widest = law.radiusAt(aHi);
  int pieces = 1;
  if (widest > 0.0 && projected > widest)
    pieces = int(std::min(64.0, std::ceil(projected / widest)));
  struct Circle {
    double x, y, r;
  };
  std::vector<Circle> circles;
  circles.reserve(std::size_t(pieces));
  double area = 0.0;
  for (int k = 0; k < pieces; ++k) {
    double a0 = aLo + (aHi - aLo) * k / pieces;
    double a1 = k + 1 == pieces ? aHi : aLo + (aHi - aLo) * (k + 1) / pieces;
    glm::dvec3 mid = o + 0.5 * (a0 + a1) * d;
    double r = 0.5 * (a1 - a0) * dxy + law.radiusAt(a1);
    r = r * (1.0 + rel) + margin;
    circles.push_back({mid.x, mid.y, r});
    area += std::numbers::pi * r * r;
  }

  // A footprint that covers much of the panel (a pointer far away or along
  // the panel) is cheaper to test vertex by vertex than to gather.
  double panelArea = (hi.x - lo.x) * (hi.y - lo.y);
  if (pts.size() < 64 || !(area < 0.3 * panelArea)) return evaluateBruteForce(ray, shape);

  std::vector<std::uint32_t> candidates;
  for (const Circle& cir : circles) {
    IndexCollector collect(cir.r * cir.r, candidates);
    const double query[2] = {cir.x, cir.y};
    impl_->tree->findNeighbors(collect, query, nanoflann::SearchParams(32, 0.0f, false));
  }

  // The output is sorted by vertex and neighbouring circles overlap. Few
  // candidates: sort and de-duplicate them. Many (a wide brush): a bitmap
  // over all vertices is linear and sorts by construction.
  std::vector<VertexWeight> out;
  if (candidates.size() <= pts.size() / 128) {
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    out.reserve(candidates.size());
    for (std::uint32_t i : candidates) {
      double w = law.weight(pts[i]);
      if (w > 0.0) out.push_back({i, w});
    }
  } else {
    std::vector<std::uint64_t> bits((pts.size() + 63) / 64, 0);
    for (std::uint32_t i : candidates) bits[i >> 6] |= std::uint64_t(1) << (i & 63);
    out.reserve(candidates.size());
    for (std::size_t word = 0; word < bits.size(); ++word)
      for (std::uint64_t b = bits[word]; b != 0; b &= b - 1) {
        auto i = std::uint32_t(word * 64 + std::size_t(__builtin_ctzll(b)));
        double w = law.weight(pts[i]);
        if (w > 0.0) out.push_back({i, w});
      }
  }
  return out;
}

}  // namespace thinvol::interaction
