// How far M_flat departs from an isometry of M_curv: lengths, areas, angles,
// per mesh (printed by `thinvol flatten`) and per vertex (the overlay).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "FlattenInternal.hpp"
#include "scene/Flatten.hpp"

namespace thinvol {

namespace {

double cornerAngle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 u = a - p, v = b - p;
  return std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v));
}

double area3(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  return 0.5 * glm::length(glm::cross(b - a, c - a));
}

// Signed area of the flat triangle seen from +z.
double signedAreaXY(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  return 0.5 * flatten::cross2(glm::dvec2(b - a), glm::dvec2(c - a));
}

constexpr double kDegrees = 180.0 / std::numbers::pi;

}  // namespace

DistortionStats measureDistortion(const MeshPair& m) {
  DistortionStats s;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  edges.reserve(m.faces.size() * 3);
  for (const Face& f : m.faces)
    for (int k = 0; k < 3; ++k)
      edges.emplace_back(std::min(f[k], f[(k + 1) % 3]), std::max(f[k], f[(k + 1) % 3]));
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  double sum2 = 0.0;
  std::size_t used = 0;
  for (auto [a, b] : edges) {
    const double lc = glm::length(m.curved[b] - m.curved[a]);
    if (!(lc > 0.0)) continue;
    const double e = (glm::length(m.flat[b] - m.flat[a]) - lc) / lc;
    sum2 += e * e;
    ++used;
  }
  s.edgeRmsRelative = used ? std::sqrt(sum2 / double(used)) : 0.0;

  s.areaRatioMin = std::numeric_limits<double>::infinity();
  s.areaRatioMax = -s.areaRatioMin;
  double angleSum = 0.0;
  std::size_t corners = 0;
  for (const Face& f : m.faces) {
    const glm::dvec3 &c0 = m.curved[f[0]], &c1 = m.curved[f[1]], &c2 = m.curved[f[2]];
    const glm::dvec3 &p0 = m.flat[f[0]], &p1 = m.flat[f[1]], &p2 = m.flat[f[2]];
    const double flatArea = signedAreaXY(p0, p1, p2);
    if (!(flatArea > 0.0)) ++s.flippedFaces;
    const double curvedArea = area3(c0, c1, c2);
    if (!(curvedArea > 0.0)) continue;
    const double ratio = flatArea / curvedArea;
    s.areaRatioMin = std::min(s.areaRatioMin, ratio);
    s.areaRatioMax = std::max(s.areaRatioMax, ratio);
    const glm::dvec3* c[3] = {&c0, &c1, &c2};
    const glm::dvec3* p[3] = {&p0, &p1, &p2};
    for (int k = 0; k < 3; ++k) {
      const double d = std::abs(cornerAngle(*p[k], *p[(k + 1) % 3], *p[(k + 2) % 3]) -
                                cornerAngle(*c[k], *c[(k + 1) % 3], *c[(k + 2) % 3])) *
                       kDegrees;
      angleSum += d;
      s.angleMaxDeg = std::max(s.angleMaxDeg, d);
      ++corners;
    }
  }
  if (corners == 0) s.areaRatioMin = s.areaRatioMax = 0.0;
  s.angleMeanDeg = corners ? angleSum / double(corners) : 0.0;
  return s;
}

VertexDistortion vertexDistortion(const MeshPair& m) {
  const std::size_t n = m.curved.size();
  std::vector<double> flatArea(n, 0.0), curvedArea(n, 0.0), angle(n, 0.0);
  std::vector<int> count(n, 0);
  for (const Face& f : m.faces) {
    const double a = signedAreaXY(m.flat[f[0]], m.flat[f[1]], m.flat[f[2]]);
    const double c = area3(m.curved[f[0]], m.curved[f[1]], m.curved[f[2]]);
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = f[k], v1 = f[(k + 1) % 3], v2 = f[(k + 2) % 3];
      flatArea[v] += a;
      curvedArea[v] += c;
      angle[v] += std::abs(cornerAngle(m.flat[v], m.flat[v1], m.flat[v2]) -
                           cornerAngle(m.curved[v], m.curved[v1], m.curved[v2])) *
                  kDegrees;
      ++count[v];
    }
  }
  VertexDistortion d;
  d.areaRatio.resize(n, 1.0);
  d.angleDeg.resize(n, 0.0);
  for (std::size_t v = 0; v < n; ++v) {
    if (curvedArea[v] > 0.0) d.areaRatio[v] = flatArea[v] / curvedArea[v];
    if (count[v] > 0) d.angleDeg[v] = angle[v] / count[v];
  }
  return d;
}

std::vector<glm::vec4> distortionOverlay(const MeshPair& m) {
  VertexDistortion d = vertexDistortion(m);
  std::vector<glm::vec4> overlay(m.curved.size(), glm::vec4(0.0f));
  for (std::size_t v = 0; v < overlay.size(); ++v) {
    // A folded-over neighbourhood (ratio <= 0) counts as fully shrunk.
    const double ratio = std::max(d.areaRatio[v], 1e-6);
    const double area = std::clamp(std::log2(ratio) / 0.5, -1.0, 1.0);
    const double shear = std::clamp(d.angleDeg[v] / 10.0, 0.0, 1.0);
    const double strength = std::max(std::abs(area), shear);
    if (!(strength > 0.0)) continue;
    const glm::dvec3 colour(std::max(area, 0.0), shear, std::max(-area, 0.0));
    const double alpha = 0.6 * strength;
    // Premultiplied, normalised so the strongest channel is 1 before alpha.
    const glm::dvec3 c = colour / std::max({colour.r, colour.g, colour.b});
    overlay[v] = glm::vec4(glm::vec3(c * alpha), float(alpha));
  }
  return overlay;
}

}  // namespace thinvol
