// Sampling one ray segment in double precision: the shared core of the thin
// and classical CPU views (spec §3 modes).
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

#include "scene/Preintegration.hpp"
#include "scene/RenderParams.hpp"
#include "scene/Volume.hpp"

namespace thinvol {

// A ray p(t) = anchor + t * dir in physical space, |dir| = 1, t in mm.
struct SegmentRay {
  glm::dvec3 anchor;     // physical point at t = 0 (p on M_curv for the thin view)
  glm::dvec3 dir;        // unit, physical
  glm::dvec3 anchorIdx;  // anchor in continuous index space
  glm::dvec3 dirIdx;     // index-space change per mm along dir
  // iso-distance: saturation reaches 1 at t = -front (before) and t = +back.
  double front = 0.0, back = 0.0;
};

SegmentRay makeSegmentRay(const Volume& v, const glm::dvec3& anchor, const glm::dvec3& dir);

// Clips [t0, t1] to the box spanned by the voxel centres, [0, dims-1] in
// index space (slab test). False if nothing is left.
bool clipToVolume(const Volume& v, const SegmentRay& r, double& t0, double& t1);
// Clips [t0, t1] to a physical axis-aligned box.
bool clipToBox(const glm::dvec3& lo, const glm::dvec3& hi, const SegmentRay& r, double& t0,
               double& t1);

struct SegmentResult {
  glm::dvec4 color{0.0};  // premultiplied rgba
  bool opaque = false;    // the ray is finished (iso hit, opacity saturated)
};

// Samples t in [t0, t1] in the given mode. DVR and MIP take n = ceil(L / h)
// samples at the midpoints of n equal steps (h = stepVoxels * min spacing);
// iso takes the n + 1 step ends, the first at or above the iso value wins,
// refined by bisection and shaded with the gradient. dvr with
// p.preintegrated takes the same n samples and the two segment ends, and
// looks the slab between two consecutive ones up in table (required then).
SegmentResult marchSegment(const Volume& v, const RenderParams& p, const SegmentRay& r, double t0,
                           double t1, std::uint64_t& samples,
                           const PreintegrationTable* table = nullptr);

// The table marchSegment needs for p (dvr with p.preintegrated), else empty.
PreintegrationTable preintegrationFor(const Volume& v, const RenderParams& p);

// Headlight shading factor of a surface with normal n seen along dir.
inline double headlight(const glm::dvec3& n, const glm::dvec3& dir) {
  double l = glm::length(n);
  // A gradient next to missing (non-finite) data shades as if head-on.
  double d = std::isfinite(l) && l > 0.0 ? std::abs(glm::dot(n / l, dir)) : 1.0;
  return 0.2 + 0.8 * d;
}

}  // namespace thinvol
