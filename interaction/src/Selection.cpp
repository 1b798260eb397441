// ROI selection of paper Sect. 5.2: the user marks a region on the flat view,
// sees it in the classical view's crop box, and grows it to the neighbouring
// windings of a rolled structure by distance in M_curv.
#include "interaction/Selection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nanoflann.hpp>

#include "PointCloud.hpp"
#include "scene/Check.hpp"

namespace thinvol::interaction {

namespace {

void checkMask(const Shell& shell, const SelectionMask& mask) {
  CHECK_MSG(mask.size() == shell.vertexCount(), "selection mask size != vertex count");
}

// The selected M_curv positions in a 3-D tree.
using CurvedTree = PointTree<3>;

}  // namespace

double squaredDistance(const glm::dvec3& a, const glm::dvec3& b) {
  glm::dvec3 d = a - b;
  return d.x * d.x + d.y * d.y + d.z * d.z;
}

SelectionMask selectInRect(const Shell& shell, const Camera& camera, const ScreenRect& rect) {
  const double x0 = std::min(rect.x0, rect.x1), x1 = std::max(rect.x0, rect.x1);
  const double y0 = std::min(rect.y0, rect.y1), y1 = std::max(rect.y0, rect.y1);
  SelectionMask mask(shell.vertexCount(), 0);
  for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
    // NaN (a point behind a perspective camera) fails every comparison.
    glm::dvec2 px = camera.project(shell.mesh.flat[v]);
    if (px.x >= x0 && px.x <= x1 && px.y >= y0 && px.y <= y1) mask[v] = 1;
  }
  return mask;
}

std::optional<Box> selectionBox(const Shell& shell, const SelectionMask& mask) {
  checkMask(shell, mask);
  Box box;
  box.lo = glm::dvec3(std::numeric_limits<double>::infinity());
  box.hi = -box.lo;
  bool any = false;
  for (std::size_t v = 0; v < mask.size(); ++v)
    if (mask[v]) {
      box.lo = glm::min(box.lo, shell.mesh.curved[v]);
      box.hi = glm::max(box.hi, shell.mesh.curved[v]);
      any = true;
    }
  if (!any) return std::nullopt;
  return box;
}

SelectionMask expandSelection(const Shell& shell, const SelectionMask& mask, double dMin,
                              double dMax) {
  checkMask(shell, mask);
  CHECK(!std::isnan(dMin) && !std::isnan(dMax));
  SelectionMask out(mask);
  if (dMax < 0.0 || dMin > dMax) return out;
  const double lo2 = dMin > 0.0 ? dMin * dMin : 0.0, hi2 = dMax * dMax;

  PointCloud cloud;
  for (std::size_t v = 0; v < mask.size(); ++v)
    if (mask[v]) cloud.points.push_back(shell.mesh.curved[v]);
  if (cloud.points.empty()) return out;
  glm::dvec3 bLo, bHi;
  boundingBox(cloud.points, bLo, bHi);
  // Farther than dMax from the selection's box is farther from every
  // selected vertex; the slack keeps the shortcut conservative under rounding.
  const glm::dvec3 slack(dMax * (1.0 + 1e-9) + 1e-12 * (glm::length(bHi - bLo) + 1.0));
  bLo -= slack;
  bHi += slack;

  CurvedTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  for (std::size_t v = 0; v < mask.size(); ++v) {
    if (mask[v]) continue;
    const glm::dvec3& p = shell.mesh.curved[v];
    if (glm::any(glm::lessThan(p, bLo)) || glm::any(glm::greaterThan(p, bHi))) continue;
    std::uint32_t nearest = 0;
    double d2 = 0.0;
    nanoflann::KNNResultSet<double, std::uint32_t> result(1);
    result.init(&nearest, &d2);
    const double query[3] = {p.x, p.y, p.z};
    tree.findNeighbors(result, query, nanoflann::SearchParams());
    if (result.size() == 0) continue;
    d2 = squaredDistance(p, cloud.points[nearest]);
    if (d2 >= lo2 && d2 <= hi2) out[v] = 1;
  }
  return out;
}

}  // namespace thinvol::interaction
