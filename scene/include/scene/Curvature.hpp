// Principal curvatures of M_curv and the ray-crossing limit of paper Sect. 7:
// transformed rays of neighbouring points cross where the sampled segment
// reaches past the focal distance 1/κ on the side of the centre of curvature.
//
// Why that side: the thin view's orthogonal ray is r = C_p (0, 0, -1) = -n,
// sampled over p + t r, t in [-front, back], so `front` extends along +n and
// `back` along -n. Along a principal direction with curvature κ and centre of
// curvature on the +n side, the normals of neighbours converge on that side
// and meet at distance 1/κ (the focal point): the front segment crosses its
// neighbours' segments once front > 1/κ, while the back segment (convex side)
// only diverges. On a cylinder of radius R whose normal points to the axis,
// rays cross exactly where front > R; back may be any length.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Mesh.hpp"
#include "scene/Shell.hpp"

namespace thinvol {

// Sign convention: κ > 0 when M_curv bends towards its normal n (the centre
// of curvature lies on the +n, front side), κ < 0 when it bends away.
struct PrincipalCurvature {
  double k1 = 0.0, k2 = 0.0;    // k1 >= k2, 1/mm
  glm::dvec3 d1{0.0}, d2{0.0};  // unit principal directions (tangent to n)

  // Distance along +n (front) / -n (back) to the nearest focal point;
  // infinite where that side is flat or convex.
  double frontFocal() const {
    return k1 > 0.0 ? 1.0 / k1 : std::numeric_limits<double>::infinity();
  }
  double backFocal() const {
    return k2 < 0.0 ? -1.0 / k2 : std::numeric_limits<double>::infinity();
  }
};

// Per-vertex curvature tensors by Rusinkiewicz's method ("Estimating
// curvatures and their derivatives on triangle meshes", 3DPVT 2004): per
// face, the least-squares second fundamental form that maps the face's edges
// to the differences of its vertex normals; per vertex, the faces' tensors
// rotated into the vertex's tangent plane and averaged with mixed Voronoi
// area weights (Meyer et al. 2003). It is exact on a cylinder sampled with
// exact normals and uses only the 1-ring, so boundary vertices get estimates
// from their half-fan. Being built from the vertex normals, which are the
// directions of the rendered orthogonal rays, it measures how fast those
// rays turn: where an angle-weighted normal leans inwards at a boundary
// (by half an edge angle on a cylinder's straight edge), the estimate drops
// (to 1/(2R) there), and so does the real crossing of those rays (at 2R).
// normals: unit vertex normals of M_curv (pass Shell::normals).
std::vector<PrincipalCurvature> principalCurvatures(const std::vector<glm::dvec3>& curved,
                                                    const std::vector<Face>& faces,
                                                    const std::vector<glm::dvec3>& normals);

// 1 where the vertex's front > frontFocal() or back > backFocal(), else 0.
std::vector<std::uint8_t> rayCrossingVertices(const Shell& shell,
                                              const std::vector<PrincipalCurvature>& curvature);

// --clamp-crossing: where front (back) exceeds the focal distance, limits it
// to factor times that distance. Returns the number of vertices changed.
std::size_t clampRayCrossing(Shell& shell, const std::vector<PrincipalCurvature>& curvature,
                             double factor = 0.9);

// The crossing overlay for Shell::overlay: red at alpha 0.7 (premultiplied)
// on flagged vertices, transparent elsewhere.
std::vector<glm::vec4> crossingOverlay(const std::vector<std::uint8_t>& flags);

}  // namespace thinvol
