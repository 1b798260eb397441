// A bounding-volume hierarchy over triangles for the CPU reference: locating
// the M_flat triangle a view ray hits (thin view) and the first hit on M_curv
// (classical view). Double precision, watertight enough for shared edges:
// barycentric tests are inclusive with a small tolerance.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Camera.hpp"
#include "scene/Mesh.hpp"

namespace thinvol {

struct TriangleHit {
  double t = 0.0;
  std::uint32_t face = 0;
  glm::dvec3 bary{0.0};  // weights of the face's vertices 0, 1, 2
};

class TriangleBvh {
 public:
  TriangleBvh(const std::vector<glm::dvec3>& positions, const std::vector<Face>& faces);

  // Nearest hit with t in [tMin, tMax]; false if none.
  bool intersect(const Ray& ray, double tMin, double tMax, TriangleHit& hit) const;

 private:
  struct Node {
    glm::dvec3 lo, hi;
    std::uint32_t first = 0, count = 0;  // leaf: triangles [first, first+count)
    std::uint32_t left = 0, right = 0;   // inner: children
  };
  const std::vector<glm::dvec3>& pos_;
  const std::vector<Face>& faces_;
  std::vector<std::uint32_t> order_;
  std::vector<Node> nodes_;

  std::uint32_t build(std::uint32_t first, std::uint32_t count, std::vector<glm::dvec3>& centroids);
  bool triangle(std::uint32_t f, const Ray& ray, double tMin, double tMax, TriangleHit& hit) const;
};

}  // namespace thinvol
