// The stability stress test's random cases (issue 6 item 3): small sheets
// with degenerate and sliver triangles, collinear 1-rings, 180° creases,
// random folds and bumps, at coordinate scales from 1e-3 to 1e5 mm with
// offsets up to 1e6 mm, seen at up to 89.9° from M_flat's normal, with zero
// and inverted ray segments.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "scene/Camera.hpp"
#include "scene/Mesh.hpp"
#include "scene/RenderParams.hpp"
#include "scene/Volume.hpp"

namespace thinvol::bench {

struct StressCase {
  std::string kind;     // the mesh pathology
  std::string segment;  // "normal", "zero", "inverted" or "mixed"
  double scale = 1.0, offset = 0.0, viewDegrees = 0.0;
  MeshPair mesh;
  std::vector<double> front, back;  // per vertex, may be zero or negative
  Volume volume;                    // 8³ voxels around M_curv
  Camera camera;                    // 16 × 16
  RenderParams params;
};

// Case i of the run seeded by rng (kinds cycle with i).
StressCase makeStressCase(int i, std::mt19937_64& rng);

}  // namespace thinvol::bench
