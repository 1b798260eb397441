// Pre-integrated classification of dvr (`--preintegrated`): a 2-D table over
// (value at a step's front end, value at its back end) of the colour and
// opacity of one step of the nominal length h, the value varying linearly
// along the step. The grey ramp TF is piecewise linear, but its opacity per
// voxel length turns into an extinction -ln(1 - min(1, k s)), so the colour
// integral has no convenient closed form: each entry is integrated
// numerically (kSubSteps midpoint sub-steps, composited front to back).
//
// The table spans the transfer function's window [tfMin, tfMax], not the
// data's range: outside the window the ramp is constant (0 below, 1 above),
// so a step is split where its linear value crosses tfMin and tfMax into at
// most three pieces, each looked up with its ends clamped into the window
// and its own length (a piece below the window is transparent, one above it
// is the exact constant step of the table's corner). A 400-wide window on
// uint16 data so gets all 256 entries, not ~1.5 of a table over 0..65535.
//
// The CPU reference (double) and the GPU (the same table in float, bilinear
// in the shader, shaders/preintegration.glsl) look it up alike. A step of
// actual length dt != h is corrected: alpha' = 1 - (1 - alpha)^(dt / h),
// colour scaled by alpha' / alpha. A step with a non-finite end value is
// transparent (docs/formats.md, "Non-finite voxels").
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "scene/RenderParams.hpp"

namespace thinvol {

struct PreintegrationTable {
  static constexpr int kDefaultSize = 256;
  static constexpr int kSubSteps = 32;

  int size = 0;                     // entries per axis
  double vMin = 0.0;                // value of entry 0 on both axes (data units): tfMin
  double vMax = 1.0;                // value of entry size - 1: tfMax (wider when the window is empty)
  double step = 1.0;                // the nominal step h (mm) the entries are for
  std::vector<glm::dvec4> entries;  // [back * size + front]: premultiplied rgb, alpha

  // The table of p's transfer function over its window for steps of h mm,
  // opacity per minSpacing mm.
  static PreintegrationTable build(const RenderParams& p, double h, double minSpacing,
                                   int size = kDefaultSize);

  // The table's range for a window [tfMin, tfMax]: the window, or a sliver
  // above tfMin when it is empty (the ramp is then a step at tfMin).
  static glm::dvec2 range(double tfMin, double tfMax);

  // One step from value front to value back, of length dt mm: split at the
  // window's ends, each piece bilinear in the table, then the step correction.
  glm::dvec4 lookup(double front, double back, double dt) const;

  // The table's parameters that decide its content, for caching.
  struct Key {
    double tfMin, tfMax, opacityScale, h, minSpacing;
    int size;
    bool operator==(const Key&) const = default;
  };
  Key key{};

 private:
  // One piece with both ends inside [vMin, vMax].
  glm::dvec4 lookupInside(double front, double back, double dt) const;
};

}  // namespace thinvol
