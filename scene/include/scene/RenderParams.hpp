// Render settings shared by the CPU reference and the GPU renderer (spec §3).
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <string_view>

#include <glm/glm.hpp>

namespace thinvol {

enum class RenderMode { Dvr, Iso, IsoDistance, Mip };
std::string_view toString(RenderMode m);  // "dvr", "iso", "iso-distance", "mip"
std::optional<RenderMode> parseRenderMode(std::string_view s);

struct Box {
  glm::dvec3 lo{0.0}, hi{0.0};
  bool operator==(const Box&) const = default;
};

struct RenderParams {
  // Member-wise (new fields included): the GPU renderer skips a frame whose
  // params, views and data did not change.
  bool operator==(const RenderParams&) const = default;
  RenderMode mode = RenderMode::Dvr;
  // Transfer-function window in data units: values <= tfMin are transparent
  // black, >= tfMax opaque white, a linear grey ramp in between. The opacity
  // is per voxel length (minimum spacing) and corrected for the actual step.
  double tfMin = 0.0, tfMax = 255.0;
  double iso = 128.0;
  double stepVoxels = 0.5;  // marching step in units of the minimum voxel spacing
  double opacityScale = 1.0;
  double earlyTerminationAlpha = 0.995;  // stop a DVR ray above this opacity
  int isoRefinement = 10;                // bisection steps for iso hits
  // dvr with a pre-integrated transfer function (`--preintegrated`).
  bool preintegrated = false;
  // Thin view: front/back scaled by 1/|r̄·n̄| (clamped), a view-independent
  // slab thickness (`--constant-thickness`; the paper's §7 limitation).
  bool constantThickness = false;
  // Skip bricks whose value range cannot contribute (`--no-ess` turns it off;
  // the image is the same either way, only the time differs).
  bool emptySpaceSkipping = true;
  // Classical view only.
  std::optional<Box> crop;  // physical, axis-aligned
  bool drawSurface = true;  // M_curv drawn inside the box
  bool wireframe = false;   // M_curv's edges drawn over the surface (`--wireframe`)
};

// Transfer function of dvr (grey ramp over the window): opacity per voxel length.
inline double tfRamp(double value, double tfMin, double tfMax) {
  double s = (value - tfMin) / (tfMax > tfMin ? tfMax - tfMin : 1e-30);
  return s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
}

// --constant-thickness: the thin view's segment [-front, back] is scaled by
// 1 / |r·n| (r the unit transformed ray, n the frame normal, so r·n = r̄·n̄),
// which keeps the slab between the offset surfaces at ±front/back whatever
// the view angle. Clamped to kMaxThicknessScale (|r·n| >= 1/4, 75.5°): at
// grazing incidence the segment would grow without bound.
constexpr double kMaxThicknessScale = 4.0;
inline double constantThicknessScale(double cosine) {
  return 1.0 / std::max(std::abs(cosine), 1.0 / kMaxThicknessScale);
}

}  // namespace thinvol
