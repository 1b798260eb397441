// ROI selection (paper Sect. 5.2): a screen rectangle selects the M_flat
// vertices whose projection falls inside; their M_curv box becomes the crop
// box of the classical view; "expand" adds M_curv vertices whose distance to
// the selection lies in [dMin, dMax] (neighbouring windings), via a k-d tree.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "scene/Camera.hpp"
#include "scene/RenderParams.hpp"
#include "scene/Shell.hpp"

namespace thinvol::interaction {

// Per-vertex mask the renderer overlays (1 = selected).
using SelectionMask = std::vector<std::uint8_t>;

struct ScreenRect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // pixels, any corner order
};

// Vertices of M_flat whose projection through camera lies in rect: the
// continuous pixel coordinates of Camera::project (pixel (i, j) covers
// [i, i+1] x [j, j+1], row 0 at the top), bounds inclusive.
SelectionMask selectInRect(const Shell& shell, const Camera& camera, const ScreenRect& rect);

// M_curv's axis-aligned box of the selected vertices (nullopt if none).
std::optional<Box> selectionBox(const Shell& shell, const SelectionMask& mask);

// Adds every M_curv vertex whose distance to the nearest selected vertex
// lies in [dMin, dMax]; selected vertices stay selected. The test is on
// squared distances, squaredDistance(p, q) in [dMin², dMax²] (dMin <= 0 means
// 0); dMax < 0 or dMin > dMax adds nothing. Cost: a k-d tree over the
// selected vertices, one nearest-neighbour query per unselected vertex near
// the selection's box.
SelectionMask expandSelection(const Shell& shell, const SelectionMask& mask, double dMin,
                              double dMax);

// |a - b|², summed in x, y, z order (the exact arithmetic expandSelection uses).
double squaredDistance(const glm::dvec3& a, const glm::dvec3& b);

}  // namespace thinvol::interaction
