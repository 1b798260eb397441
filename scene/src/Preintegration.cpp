#include "scene/Preintegration.hpp"

#include <algorithm>
#include <cmath>

#include "scene/Check.hpp"

namespace thinvol {

glm::dvec2 PreintegrationTable::range(double tfMin, double tfMax) {
  if (tfMax > tfMin) return {tfMin, tfMax};
  return {tfMin, tfMin + std::max(1e-6, 1e-6 * std::abs(tfMin))};
}

PreintegrationTable PreintegrationTable::build(const RenderParams& p, double h, double minSpacing,
                                               int size) {
  CHECK(size >= 2 && h > 0.0 && minSpacing > 0.0);
  PreintegrationTable t;
  t.size = size;
  const glm::dvec2 r = range(p.tfMin, p.tfMax);
  t.vMin = r.x;
  t.vMax = r.y;
  t.step = h;
  t.key = {p.tfMin, p.tfMax, p.opacityScale, h, minSpacing, size};
  t.entries.resize(std::size_t(size) * size);
  // Each sub-step is post-classified with the per-voxel-length opacity
  // corrected for its length, exactly as marchSegment does for whole steps.
  const double exponent = h / kSubSteps / minSpacing;
  const double dv = (t.vMax - t.vMin) / double(size - 1);
  for (int b = 0; b < size; ++b) {
    const double vb = b + 1 == size ? t.vMax : t.vMin + b * dv;
    for (int f = 0; f < size; ++f) {
      const double vf = f + 1 == size ? t.vMax : t.vMin + f * dv;
      glm::dvec3 c(0.0);
      double a = 0.0;
      for (int j = 0; j < kSubSteps; ++j) {
        const double v = vf + (j + 0.5) / kSubSteps * (vb - vf);
        const double s = tfRamp(v, p.tfMin, p.tfMax);
        const double alpha0 = std::min(1.0, s * p.opacityScale);
        if (alpha0 <= 0.0) continue;
        const double alpha = 1.0 - std::pow(1.0 - alpha0, exponent);
        c += (1.0 - a) * alpha * glm::dvec3(s);
        a += (1.0 - a) * alpha;
      }
      t.entries[std::size_t(b) * size + f] = glm::dvec4(c, a);
    }
  }
  return t;
}

glm::dvec4 PreintegrationTable::lookupInside(double front, double back, double dt) const {
  const double scale = double(size - 1) / (vMax - vMin);
  auto coord = [&](double v, int& i0, double& w) {
    double u = (v - vMin) * scale;
    u = u > 0.0 ? std::min(u, double(size - 1)) : 0.0;
    i0 = std::min(int(u), size - 2);
    w = u - i0;
  };
  int f0, b0;
  double wf, wb;
  coord(front, f0, wf);
  coord(back, b0, wb);
  auto at = [&](int f, int b) { return entries[std::size_t(b) * size + f]; };
  glm::dvec4 e = glm::mix(glm::mix(at(f0, b0), at(f0 + 1, b0), wf),
                          glm::mix(at(f0, b0 + 1), at(f0 + 1, b0 + 1), wf), wb);
  if (!(e.a > 0.0)) return glm::dvec4(0.0);
  const double alpha = e.a >= 1.0 ? 1.0 : 1.0 - std::pow(1.0 - e.a, dt / step);
  return glm::dvec4(glm::dvec3(e) * (alpha / e.a), alpha);
}

glm::dvec4 PreintegrationTable::lookup(double front, double back, double dt) const {
  // Non-finite ends: missing data, transparent. Both ends at or below the
  // window start: the whole step is transparent.
  if (key.opacityScale <= 0.0 || !std::isfinite(front) || !std::isfinite(back)) return {};
  if (front <= vMin && back <= vMin) return {};
  if (front <= vMax && back <= vMax && front >= vMin && back >= vMin)
    return lookupInside(front, back, dt);
  // The fractions of the step where the linear value crosses the window's
  // ends; each piece between them lies below, inside or above the window.
  double cut[4] = {0.0, 1.0, 1.0, 1.0};
  int n = 1;
  const double dv = back - front;
  for (double edge : {vMin, vMax}) {
    const double u = (edge - front) / dv;
    if (u > 0.0 && u < 1.0) cut[n++] = u;
  }
  if (n == 3 && cut[1] > cut[2]) std::swap(cut[1], cut[2]);
  cut[n++] = 1.0;
  glm::dvec4 sum(0.0);
  for (int i = 0; i + 1 < n; ++i) {
    const double len = (cut[i + 1] - cut[i]) * dt;
    if (!(len > 0.0)) continue;
    const double va = std::clamp(front + cut[i] * dv, vMin, vMax);
    const double vb = std::clamp(front + cut[i + 1] * dv, vMin, vMax);
    if (va <= vMin && vb <= vMin) continue;
    const glm::dvec4 e = lookupInside(va, vb, len);
    sum += glm::dvec4((1.0 - sum.a) * glm::dvec3(e), (1.0 - sum.a) * e.a);
  }
  return sum;
}

}  // namespace thinvol
