// nanoflann's dataset interface over a vector of points, and k-d trees of the
// first Dim coordinates (2: M_flat's x, y, which lies in z = 0; 3: M_curv).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>
#include <nanoflann.hpp>

namespace thinvol::interaction {

struct PointCloud {
  std::vector<glm::dvec3> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][int(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;  // let nanoflann compute it
  }
};

template <int Dim>
using PointTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                        PointCloud, Dim, std::uint32_t>;

}  // namespace thinvol::interaction
