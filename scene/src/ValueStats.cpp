#include "scene/ValueStats.hpp"

#include <algorithm>
#include <cmath>

#include "scene/Frames.hpp"

namespace thinvol {

SampleStats sampleStats(std::vector<double> values) {
  SampleStats s;
  const auto finiteEnd =
      std::partition(values.begin(), values.end(), [](double x) { return std::isfinite(x); });
  s.nonFinite = std::uint64_t(values.end() - finiteEnd);
  values.erase(finiteEnd, values.end());
  s.samples = values.size();
  if (values.empty()) return s;
  auto at = [&](double q) {
    const std::size_t k = std::min(values.size() - 1, std::size_t(q * double(values.size() - 1)));
    std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
    return values[k];
  };
  s.p01 = at(0.01);
  s.p50 = at(0.5);
  s.p995 = at(0.995);
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  s.min = *lo;
  s.max = *hi;
  return s;
}

SampleStats shellSampleStats(const Volume& v, const std::vector<glm::dvec3>& curved,
                             const std::vector<Face>& faces, double front, double back,
                             std::size_t maxFaces) {
  std::vector<double> values;
  if (v.empty() || faces.empty()) return sampleStats(std::move(values));
  const double h = 0.5 * v.minSpacing();
  const int steps = std::max(3, int(std::ceil((front + back) / h)) + 1);
  const std::size_t stride = std::max<std::size_t>(1, faces.size() / std::max<std::size_t>(1, maxFaces));
  const glm::dvec3 hi = glm::dvec3(v.dims() - 1);
  values.reserve((faces.size() / stride + 1) * std::size_t(steps));
  for (std::size_t f = 0; f < faces.size(); f += stride) {
    const glm::dvec3 &a = curved[faces[f][0]], &b = curved[faces[f][1]], &c = curved[faces[f][2]];
    const glm::dvec3 n = faceNormal(a, b, c);
    if (n == glm::dvec3(0.0)) continue;
    const glm::dvec3 centre = (a + b + c) / 3.0;
    for (int k = 0; k < steps; ++k) {
      const double t = -front + (front + back) * double(k) / double(steps - 1);
      const glm::dvec3 i = v.physicalToIndex(centre + t * n);
      if (glm::any(glm::lessThan(i, glm::dvec3(0.0))) || glm::any(glm::greaterThan(i, hi))) continue;
      values.push_back(v.sampleIndex(i));
    }
  }
  return sampleStats(std::move(values));
}

std::pair<double, double> percentileWindow(const SampleStats& s) {
  double lo = s.p01, hi = s.p995;
  const double scale = std::max({1.0, std::abs(s.p01), std::abs(s.p995)});
  if (!(hi - lo > 1e-6 * scale)) {
    // (Nearly) constant data: a window around it, so that it shows half grey.
    const double half = std::max(0.5 * (s.max - s.min), 1e-3 * scale);
    lo = s.p50 - half;
    hi = s.p50 + half;
  }
  return {lo, hi};
}

}  // namespace thinvol
