// Shell: the guiding surface with everything the thin view needs per vertex:
// M_curv + M_flat, 1-rings, vertex normals, frames C_v, front/back lengths.
#pragma once

#include <vector>

#include "scene/Frames.hpp"
#include "scene/Mesh.hpp"

namespace thinvol {

// Axis-aligned bounding box of points (lo = +inf, hi = -inf when empty).
void boundingBox(const std::vector<glm::dvec3>& points, glm::dvec3& lo, glm::dvec3& hi);

struct Shell {
  MeshPair mesh;
  Adjacency adjacency;
  std::vector<glm::dvec3> normals;  // angle-weighted vertex normals of M_curv
  std::vector<Frame> frames;        // C_v per vertex
  // Spec §2: front = -ℓ⁻ >= 0, back = ℓ⁺ >= 0, physical units, per vertex.
  std::vector<double> front, back;
  // The signed slab offset per vertex (mm, positive away from the viewer):
  // the segment is t in [offset - front, offset + back] along the
  // transformed ray (the paper's ℓ⁻, ℓ⁺ are signed; --offset). 0 by default.
  std::vector<double> offset;
  // Optional per-vertex colour overlay on the thin view (premultiplied rgba,
  // interpolated barycentrically, composited over the rendered colour):
  // selections, distortion and ray-crossing maps. Empty: none.
  std::vector<glm::vec4> overlay;
  FallbackCounts fallbacks;  // taken while building normals and frames
  FrameTolerances tolerances;

  // Builds adjacency, normals and frames; front/back set to constants,
  // offset to 0.
  static Shell build(MeshPair mesh, double front, double back, const FrameTolerances& tol = {});
  void recomputeFrames();

  std::size_t vertexCount() const { return mesh.curved.size(); }
  // Axis-aligned boxes.
  void flatBounds(glm::dvec3& lo, glm::dvec3& hi) const;
  void curvedBounds(glm::dvec3& lo, glm::dvec3& hi) const;
};

}  // namespace thinvol
