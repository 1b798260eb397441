#include "scene/Shell.hpp"

#include <limits>

namespace thinvol {

Shell Shell::build(MeshPair mesh, double front, double back, const FrameTolerances& tol) {
  Shell s;
  s.mesh = std::move(mesh);
  s.tolerances = tol;
  s.adjacency = Adjacency(s.mesh.curved.size(), s.mesh.faces);
  s.front.assign(s.mesh.curved.size(), front);
  s.back.assign(s.mesh.curved.size(), back);
  s.offset.assign(s.mesh.curved.size(), 0.0);
  s.recomputeFrames();
  return s;
}

void Shell::recomputeFrames() {
  fallbacks = {};
  normals = vertexNormals(mesh.curved, mesh.faces, adjacency, fallbacks, tolerances);
  frames = vertexFrames(mesh, adjacency, normals, fallbacks, tolerances);
}

void boundingBox(const std::vector<glm::dvec3>& pts, glm::dvec3& lo, glm::dvec3& hi) {
  lo = glm::dvec3(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (const auto& p : pts) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
}

void Shell::flatBounds(glm::dvec3& lo, glm::dvec3& hi) const {
  boundingBox(mesh.flat, lo, hi);
}
void Shell::curvedBounds(glm::dvec3& lo, glm::dvec3& hi) const {
  boundingBox(mesh.curved, lo, hi);
}

}  // namespace thinvol
