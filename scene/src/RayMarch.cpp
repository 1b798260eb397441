#include "RayMarch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "scene/Check.hpp"

namespace thinvol {

SegmentRay makeSegmentRay(const Volume& v, const glm::dvec3& anchor, const glm::dvec3& dir) {
  SegmentRay r;
  r.anchor = anchor;
  r.dir = dir;
  r.anchorIdx = v.physicalToIndex(anchor);
  r.dirIdx = v.physicalToIndex(anchor + dir) - r.anchorIdx;
  return r;
}

namespace {

bool clipSlabs(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo, const glm::dvec3& hi,
               double& t0, double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-300) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 > t0;
}

}  // namespace

bool clipToVolume(const Volume& v, const SegmentRay& r, double& t0, double& t1) {
  return clipSlabs(r.anchorIdx, r.dirIdx, glm::dvec3(0.0), glm::dvec3(v.dims() - glm::ivec3(1)), t0,
                   t1);
}

bool clipToBox(const glm::dvec3& lo, const glm::dvec3& hi, const SegmentRay& r, double& t0,
               double& t1) {
  return clipSlabs(r.anchor, r.dir, lo, hi, t0, t1);
}

namespace {

double sampleAt(const Volume& v, const SegmentRay& r, double t) {
  return v.sampleIndex(r.anchorIdx + t * r.dirIdx);
}

glm::dvec4 isoColor(const Volume& v, const RenderParams& p, const SegmentRay& r, double t) {
  double shade = headlight(v.gradientPhysical(r.anchor + t * r.dir), r.dir);
  glm::dvec3 base(1.0);
  if (p.mode == RenderMode::IsoDistance) {
    // Spec §3: red before M_curv (t < 0, towards the viewer), blue behind it,
    // saturation growing with |t| up to the segment's length on that side.
    double len = t < 0.0 ? r.front : r.back;
    double sat = len > 0.0 ? std::min(1.0, std::abs(t) / len) : 0.0;
    base = t < 0.0 ? glm::dvec3(1.0, 1.0 - sat, 1.0 - sat) : glm::dvec3(1.0 - sat, 1.0 - sat, 1.0);
  }
  return glm::dvec4(base * shade, 1.0);
}

}  // namespace

PreintegrationTable preintegrationFor(const Volume& v, const RenderParams& p) {
  if (p.mode != RenderMode::Dvr || !p.preintegrated) return {};
  return PreintegrationTable::build(p, std::max(1e-6, p.stepVoxels) * v.minSpacing(),
                                    v.minSpacing());
}

SegmentResult marchSegment(const Volume& v, const RenderParams& p, const SegmentRay& r, double t0,
                           double t1, std::uint64_t& samples, const PreintegrationTable* table) {
  SegmentResult out;
  double len = t1 - t0;
  if (!(len > 1e-12)) return out;  // zero-length or inverted segment: nothing to sample
  double h = std::max(1e-6, p.stepVoxels) * v.minSpacing();
  // The guard keeps float front/back that wobble by an ulp around a whole
  // number of steps on the same n as the GPU pass (which uses the same guard).
  long n = std::max(1L, long(std::ceil(len / h - 1e-4)));
  double dt = len / double(n);

  if (p.mode == RenderMode::Dvr && p.preintegrated) {
    // The samples post-classification takes (the n step midpoints) and the
    // two segment ends; each slab between consecutive ones (dt long, dt / 2
    // at the ends) is looked up in the table from its two end values.
    CHECK_MSG(table && table->size > 0, "preintegrated dvr needs its table");
    glm::dvec3 c(0.0);
    double a = 0.0;
    auto composite = [&](const glm::dvec4& e) {
      c += (1.0 - a) * glm::dvec3(e);
      a += (1.0 - a) * e.a;
      return a >= p.earlyTerminationAlpha;
    };
    double front = sampleAt(v, r, t0 + 0.5 * dt);
    samples += 2;
    bool done = composite(table->lookup(sampleAt(v, r, t0), front, 0.5 * dt));
    for (long k = 0; k + 1 < n && !done; ++k) {
      double back = sampleAt(v, r, t0 + (k + 1.5) * dt);
      ++samples;
      done = composite(table->lookup(front, back, dt));
      front = back;
    }
    if (!done) {
      ++samples;
      done = composite(table->lookup(front, sampleAt(v, r, t1), 0.5 * dt));
    }
    out.opaque = done;
    out.color = glm::dvec4(c, a);
    return out;
  }

  if (p.mode == RenderMode::Dvr) {
    // Opacity per voxel length, corrected for the actual step (dt / spacing).
    double exponent = dt / v.minSpacing();
    glm::dvec3 c(0.0);
    double a = 0.0;
    for (long k = 0; k < n; ++k) {
      const double value = sampleAt(v, r, t0 + (k + 0.5) * dt);
      ++samples;
      if (!std::isfinite(value)) continue;  // missing data: transparent
      double s = tfRamp(value, p.tfMin, p.tfMax);
      double alpha0 = std::min(1.0, s * p.opacityScale);
      if (alpha0 <= 0.0) continue;
      double alpha = 1.0 - std::pow(1.0 - alpha0, exponent);
      c += (1.0 - a) * alpha * glm::dvec3(s);
      a += (1.0 - a) * alpha;
      if (a >= p.earlyTerminationAlpha) {
        out.opaque = true;
        break;
      }
    }
    out.color = glm::dvec4(c, a);
    return out;
  }

  if (p.mode == RenderMode::Mip) {
    double vmax = -std::numeric_limits<double>::infinity();
    for (long k = 0; k < n; ++k) {
      const double value = sampleAt(v, r, t0 + (k + 0.5) * dt);
      ++samples;
      if (std::isfinite(value)) vmax = std::max(vmax, value);  // missing data: ignored
    }
    double s = tfRamp(vmax, p.tfMin, p.tfMax);
    out.color = glm::dvec4(s, s, s, s);
    return out;
  }

  // iso and iso-distance: first step end at or above the iso value (a
  // non-finite sample is missing data: below it, never a hit).
  double prevT = t0;
  for (long k = 0; k <= n; ++k) {
    double t = t0 + k * dt;
    double value = sampleAt(v, r, t);
    ++samples;
    if (!(std::isfinite(value) && value >= p.iso)) {
      prevT = t;
      continue;
    }
    double lo = prevT, hi = t;
    if (k > 0) {
      for (int i = 0; i < p.isoRefinement; ++i) {
        double mid = 0.5 * (lo + hi);
        ++samples;
        const double m = sampleAt(v, r, mid);
        if (std::isfinite(m) && m >= p.iso)
          hi = mid;
        else
          lo = mid;
      }
    }
    out.color = isoColor(v, p, r, hi);
    out.opaque = true;
    return out;
  }
  return out;
}

}  // namespace thinvol
