// M_flat overlapping itself (flatOverlaps, check's "flat overlaps"): none on
// a grid or a phantom; a strip wound 1.15 times round (its last 0.15 turn
// lies on its first) overlaps there, and the thin view's fragment there is
// the higher-numbered face, as the GPU's primitive order draws it.
#include <gtest/gtest.h>

#include <cmath>

#include "TestMeshes.hpp"
#include "TestPhantoms.hpp"
#include "scene/Mesh.hpp"
#include "scene/Shell.hpp"
#include "scene/CpuRenderer.hpp"

namespace thinvol {
namespace {

constexpr double kPi = 3.14159265358979323846;

// u along the strip (angle u / R), v across it (radius R + v); M_curv a
// helix that rises 0.5 mm per mm of u, so it never meets itself.
MeshPair woundStrip(double turns) {
  const double R = 10.0, L = turns * 2.0 * kPi * R;
  MeshPair m = test::gridPair(120, 3, L, 3.0, [&](double u, double v) {
    const double a = -u / R, r = R + v;
    return glm::dvec3(r * std::cos(a), r * std::sin(a), 0.5 * u);
  });
  for (std::size_t i = 0; i < m.flat.size(); ++i) {
    const double a = -m.flat[i].x / R, r = R + m.flat[i].y;
    m.flat[i] = glm::dvec3(r * std::cos(a), r * std::sin(a), 0.0);
  }
  return m;
}

TEST(FlatOverlap, NoneOnAGridOrAPhantom) {
  const MeshPair grid = test::gridPair(30, 20, 3.0, 2.0, [](double u, double v) {
    return glm::dvec3(u, v, std::sin(u));
  });
  EXPECT_EQ(flatOverlaps(grid).pairs, 0u);
  EXPECT_EQ(flatOverlaps(test::cachedPhantom("scroll").mesh).pairs, 0u);
  EXPECT_EQ(flatOverlaps(woundStrip(0.9)).pairs, 0u) << "less than a turn";
}

TEST(FlatOverlap, AWoundStripOverlapsAndTheHigherFaceWins) {
  const MeshPair m = woundStrip(1.15);
  const FlatOverlap o = flatOverlaps(m);
  // 0.15 of 1.15 turns lies on the start: about 2 x 13 % of the 720 faces.
  EXPECT_GT(o.faces, 120u);
  EXPECT_LT(o.faces, 260u);
  EXPECT_GT(o.pairs, o.faces / 2);
  // The thin view of the overlap: every vertex coloured by its turn (the
  // overlay, opaque): the pixels where the turns overlap show the second,
  // higher-numbered one, the rest either.
  Volume v(glm::ivec3(8), VoxelType::U8);
  v.setOrigin(glm::dvec3(-15.0, -15.0, 0.0));
  v.setSpacing(glm::dvec3(5.0));
  v.updateStatistics();
  Shell shell = Shell::build(m, 1.0, 1.0);
  shell.overlay.resize(shell.vertexCount());
  for (std::size_t i = 0; i < shell.vertexCount(); ++i)
    shell.overlay[i] = (i % 121) <= 60 ? glm::vec4(1, 0, 0, 1) : glm::vec4(0, 0, 1, 1);
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  const Camera cam = Camera::fit(lo, hi, 200, 200);
  RenderParams p;
  const ImageRGBA img = renderThinCpu(v, shell, cam, p, {});
  int overlapped = 0;
  for (double a = 0.02; a < 0.15 * 2.0 * kPi - 0.02; a += 0.02) {
    const glm::dvec3 q(11.5 * std::cos(-a), 11.5 * std::sin(-a), 0.0);
    // The pixel of q in the fit camera (orthographic, looking down -z).
    const int x = int((q.x - (cam.target.x - 0.5 * cam.orthoWidth)) / cam.orthoWidth * cam.width);
    const int y = int(((cam.target.y + 0.5 * cam.orthoHeight) - q.y) / cam.orthoHeight * cam.height);
    const glm::vec4 c = img.at(x, y);
    EXPECT_EQ(c, glm::vec4(0, 0, 1, 1)) << "angle " << a << " pixel " << x << "," << y;
    ++overlapped;
  }
  EXPECT_GT(overlapped, 30);
}

}  // namespace
}  // namespace thinvol
