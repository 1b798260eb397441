// Flattening: M_flat from M_curv (issue 7). The paper leaves making M_flat to
// external tools; thinvol does it itself with the two methods scroll tools
// use: LSCM (Lévy et al. 2002, conformal, linear) and ARAP (Liu et al. 2008,
// as-rigid-as-possible local/global, initialised by LSCM). Also the
// distortion measures that `thinvol flatten` prints and the distortion
// overlay of the flat view.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Mesh.hpp"
#include "scene/Result.hpp"

namespace thinvol {

enum class FlattenMethod { Lscm, Arap };

struct FlattenOptions {
  FlattenMethod method = FlattenMethod::Arap;
  int maxIterations = 100;  // ARAP: cap on local/global iterations
  double tolerance = 1e-6;  // ARAP: stop when the energy's relative change is below this
  // Called with the finished fraction (0..1); may be empty.
  std::function<void(double)> progress;
};

struct FlattenResult {
  // M_flat, per vertex of M_curv (same order): z = 0, faces CCW from +z
  // (mirrored in x if the solve came out clockwise), rotated so that its
  // smallest-area bounding rectangle is axis-aligned and landscape with
  // vertex 0 nearest the lower-left corner, total area equal to M_curv's,
  // translated so that its bounding box starts at the origin.
  std::vector<glm::dvec3> flat;
  int iterations = 0;     // ARAP local/global iterations run (0 for LSCM)
  bool converged = true;  // ARAP: the tolerance was met before the cap
  double energy = 0.0;    // ARAP energy at the end, relative to M_curv's area
};

// Checks that M_curv can be flattened: finite coordinates, indices in range,
// no face repeating a vertex, manifold, no unused vertex, one boundary loop,
// Euler characteristic 1 (an open disc, spec §2), some non-degenerate face.
// name is used in messages (usually the file path).
Result<void> checkDisc(const std::vector<glm::dvec3>& curved, const std::vector<Face>& faces,
                       const std::string& name);

// checkDisc, then the method; the result is normalised as FlattenResult says.
Result<FlattenResult> flattenMesh(const std::vector<glm::dvec3>& curved,
                                  const std::vector<Face>& faces, const FlattenOptions& options,
                                  const std::string& name);

// The raw solvers, on a mesh that passed checkDisc; results are not
// normalised (no area scaling, translation or mirroring).
// LSCM with two pinned vertices: the two boundary vertices farthest apart
// (a double sweep), placed at their 3-D distance on the x axis.
std::vector<glm::dvec2> solveLscm(const std::vector<glm::dvec3>& curved,
                                  const std::vector<Face>& faces);
// ARAP from the start parameterisation `init`; fills iterations, converged
// and energy of `info` (its flat is left alone).
std::vector<glm::dvec2> solveArap(const std::vector<glm::dvec3>& curved,
                                  const std::vector<Face>& faces, std::vector<glm::dvec2> init,
                                  const FlattenOptions& options, FlattenResult& info);

// Distortion of M_flat against M_curv.
struct DistortionStats {
  // sqrt(mean over the unique edges of ((l_flat - l_curv) / l_curv)^2).
  double edgeRmsRelative = 0.0;
  // Per face flat area / curved area (faces of zero curved area left out).
  double areaRatioMin = 0.0, areaRatioMax = 0.0;
  // |angle_flat - angle_curv| over all face corners, degrees.
  double angleMeanDeg = 0.0, angleMaxDeg = 0.0;
  std::size_t flippedFaces = 0;  // faces with signed area <= 0 seen from +z
};
DistortionStats measureDistortion(const MeshPair& mesh);

// Per vertex: the area ratio of its incident faces (sum flat / sum curved)
// and the mean corner angle distortion (degrees) of its incident faces.
struct VertexDistortion {
  std::vector<double> areaRatio;
  std::vector<double> angleDeg;
};
VertexDistortion vertexDistortion(const MeshPair& mesh);

// The distortion overlay (premultiplied rgba per vertex, for Shell::overlay):
// red where M_flat stretches (area ratio > 1), blue where it shrinks, full at
// a factor of sqrt(2) (|log2| = 0.5); green grows with the angle distortion,
// full at 10 degrees (so shear-heavy areas turn yellow or cyan). The opacity
// is 0.6 times the stronger of the two, so undistorted areas stay clear.
std::vector<glm::vec4> distortionOverlay(const MeshPair& mesh);

}  // namespace thinvol
