// Pre-integrated classification of dvr (`--preintegrated`): a 2-D table over
// (value at a step's front end, value at its back end) of the colour and
// opacity of one step of the nominal length h, the value varying linearly
// along the step. The grey ramp TF is piecewise linear, but its opacity per
// voxel length turns into an extinction -ln(1 - min(1, k s)), so the colour
// integral has no convenient closed form: each entry is integrated
// numerically (kSubSteps midpoint sub-steps, composited front to back). The
// CPU reference (double) and the GPU (the same table in float, bilinear in
// the shader) look it up alike. A step of actual length dt != h is
// corrected: alpha' = 1 - (1 - alpha)^(dt / h), colour scaled by alpha' / alpha.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "scene/RenderParams.hpp"

namespace thinvol {

struct PreintegrationTable {
  static constexpr int kDefaultSize = 256;
  static constexpr int kSubSteps = 32;

  int size = 0;                     // entries per axis
  double vMin = 0.0;                // value of entry 0 on both axes (data units)
  double vMax = 1.0;                // value of entry size - 1
  double step = 1.0;                // the nominal step h (mm) the entries are for
  std::vector<glm::dvec4> entries;  // [back * size + front]: premultiplied rgb, alpha

  // The table of p's transfer function for steps of h mm over values in
  // [vMin, vMax] (the volume's range), opacity per minSpacing mm.
  static PreintegrationTable build(const RenderParams& p, double h, double minSpacing, double vMin,
                                   double vMax, int size = kDefaultSize);

  // One step from value front to value back, of length dt mm: bilinear in
  // the table (values clamped to its range), then the step correction.
  glm::dvec4 lookup(double front, double back, double dt) const;

  // The table's parameters that decide its content, for caching.
  struct Key {
    double tfMin, tfMax, opacityScale, h, minSpacing, vMin, vMax;
    int size;
    bool operator==(const Key&) const = default;
  };
  Key key{};
};

}  // namespace thinvol
