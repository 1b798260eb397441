// Spec §2's robustness policy: every degenerate case gives finite, sensible
// frames, and each fallback is counted.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "TestMeshes.hpp"
#include "scene/Frames.hpp"
#include "scene/Shell.hpp"

namespace thinvol {
namespace {

using test::Diagonal;
using test::gridPair;

bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

void expectValidFrames(const Shell& s) {
  for (std::size_t v = 0; v < s.frames.size(); ++v) {
    const Frame& f = s.frames[v];
    ASSERT_TRUE(finite(f.x) && finite(f.y) && finite(f.n)) << "vertex " << v;
    EXPECT_NEAR(glm::length(f.x), 1.0, 1e-9) << "vertex " << v;
    EXPECT_NEAR(glm::length(f.n), 1.0, 1e-9) << "vertex " << v;
    EXPECT_NEAR(glm::dot(f.x, f.n), 0.0, 1e-9) << "vertex " << v;
    EXPECT_NEAR(glm::determinant(f.matrix()), 1.0, 1e-9) << "vertex " << v;
  }
}

glm::dvec3 plane(double u, double v) {
  return {u, v, 0.0};
}

TEST(FramesRobustness, ZeroAreaFaceAndIsolatedNormal) {
  // Forward diagonals: the corner (n, 0) belongs to one face only. Collapsing
  // it onto its neighbour makes that face zero-area and leaves the vertex with
  // no usable face for its normal.
  MeshPair m = gridPair(4, 4, 1.0, 1.0, plane, Diagonal::Forward);
  m.curved[4] = m.curved[3];
  Shell s = Shell::build(m, 1, 1);
  expectValidFrames(s);
  EXPECT_EQ(s.fallbacks[Fallback::ZeroAreaFace], 1u);
  EXPECT_EQ(s.fallbacks[Fallback::IsolatedNormal], 1u);
  EXPECT_NEAR(glm::length(s.normals[4] - glm::dvec3(0, 0, 1)), 0.0, 1e-12);
}

TEST(FramesRobustness, CancellingNormalsFallBack) {
  // A strip folded by 180 degrees along u = 0.5 (the right half lies on the
  // left one, facing the other way), then rotated: the fold line's incident
  // normals cancel to rounding noise (~1e-16 of their weights), which is no
  // direction, and must take the fallback (an absolute 1e-300 threshold
  // took the noise for a normal).
  std::mt19937 rng(7);
  const glm::dmat3 rot = test::randomRotation(rng);
  MeshPair m = gridPair(4, 2, 1.0, 0.5, [&](double u, double v) {
    return rot * glm::dvec3(std::min(u, 1.0 - u) + 0.1, v + 0.2, 0.3);
  });
  Shell s = Shell::build(m, 1, 1);
  expectValidFrames(s);
  EXPECT_GE(s.fallbacks[Fallback::IsolatedNormal], 3u) << "the three vertices on the fold";
  // Away from the fold the normal is the faces' (left half +z, rotated).
  EXPECT_NEAR(glm::length(s.normals[0] - rot * glm::dvec3(0, 0, 1)), 0.0, 1e-9);
}

TEST(FramesRobustness, CollinearRing) {
  // A vertex whose only face is a sliver in M_flat: its 1-ring is collinear
  // and the frame operator S is singular.
  MeshPair m;
  m.flat = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}};
  m.curved = {{0, 0, 0}, {1, 0, 0.1}, {2, 0, 0}, {1, 1, 0}};
  m.faces = {{0, 1, 2}, {1, 3, 2}};  // vertex 0: ring {1, 2}, both on the x axis
  Shell s = Shell::build(m, 1, 1);
  expectValidFrames(s);
  EXPECT_GE(s.fallbacks[Fallback::CollinearRing], 1u);
}

TEST(FramesRobustness, CollinearRingUsesLargestFaceTangentMap) {
  // Same singular S, but an incident face with area: its tangent map gives x.
  MeshPair m = gridPair(2, 2, 1.0, 1.0, [](double u, double v) { return glm::dvec3(v, -u, 0.0); });
  FrameTolerances tol;
  tol.singularFrame = 10.0;  // treat every ring as singular
  Shell s = Shell::build(m, 1, 1, tol);
  expectValidFrames(s);
  EXPECT_EQ(s.fallbacks[Fallback::CollinearRing], s.vertexCount());
  // A rotation by -90° about z: flat x maps to curved -y.
  for (const Frame& f : s.frames) EXPECT_NEAR(glm::length(f.x - glm::dvec3(0, -1, 0)), 0.0, 1e-12);
}

TEST(FramesRobustness, TangentAlongNormal) {
  // A ring folded onto itself along x̄ (a' == c'): x̂ = 0, so x comes from ŷ.
  MeshPair m;
  m.flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  m.curved = {{0, 0, 0}, {0.3, 0, 1}, {0, 1, 0.2}, {0.3, 0, 1}, {0, -1, 0.2}};
  m.faces = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}};
  Shell s = Shell::build(m, 1, 1);
  expectValidFrames(s);
  EXPECT_GE(s.fallbacks[Fallback::TangentAlongNormal], 1u);
  // Forcing the threshold exercises the same path on a regular surface: the
  // result must still be the identity for a flat pair (x = ŷ × n).
  FrameTolerances tol;
  tol.parallelTangent = 2.0;
  Shell flat = Shell::build(gridPair(3, 3, 1.0, 1.0, plane), 1, 1, tol);
  expectValidFrames(flat);
  EXPECT_EQ(flat.fallbacks[Fallback::TangentAlongNormal], flat.vertexCount());
  for (const Frame& f : flat.frames)
    EXPECT_NEAR(glm::length(f.x - glm::dvec3(1, 0, 0)), 0.0, 1e-12);
}

TEST(FramesRobustness, FoldNormalFallsBackToFaceNormal) {
  Frame up, down;
  down.n = {0, 0, -1};
  down.y = {0, -1, 0};
  FallbackCounts c;
  glm::dvec3 faceN(1, 0, 0);
  Frame f = interpolateFrame(up, down, up, {0.5, 0.5, 0.0}, faceN, &c);
  EXPECT_EQ(c[Fallback::FoldNormal], 1u);
  EXPECT_NEAR(glm::length(f.n - faceN), 0.0, 1e-12);
  EXPECT_NEAR(glm::dot(f.x, f.n), 0.0, 1e-12);
  EXPECT_NEAR(glm::determinant(f.matrix()), 1.0, 1e-12);
  // Even a degenerate face normal gives a finite frame.
  Frame g = interpolateFrame(up, down, up, {0.5, 0.5, 0.0}, glm::dvec3(0.0), &c);
  EXPECT_TRUE(finite(g.n) && finite(g.x) && finite(g.y));
}

TEST(FramesRobustness, InterpolatedTangentAlongNormal) {
  // Vertex x axes that interpolate onto the interpolated normal: x is rebuilt
  // from y (x = y × n).
  Frame onlyX;
  onlyX.x = {0, 0, 1};
  onlyX.y = {0, 1, 0};
  onlyX.n = {0, 0, 1};
  FallbackCounts k;
  Frame r = interpolateFrame(onlyX, onlyX, onlyX, {0.2, 0.3, 0.5}, glm::dvec3(0, 0, 1), &k);
  EXPECT_EQ(k[Fallback::InterpolatedTangent], 1u);
  EXPECT_NEAR(glm::length(r.x - glm::dvec3(1, 0, 0)), 0.0, 1e-12);
  EXPECT_NEAR(glm::determinant(r.matrix()), 1.0, 1e-12);
  // A regular frame takes no fallback.
  Frame id;
  FallbackCounts none;
  interpolateFrame(id, id, id, {0.2, 0.3, 0.5}, glm::dvec3(0, 0, 1), &none);
  EXPECT_EQ(none.total(), 0u);
}

TEST(FramesRobustness, BoundaryVertexWithTwoNeighbours) {
  // Backward diagonals: the corner (0, 0) has exactly two neighbours.
  MeshPair m = gridPair(
      4, 4, 1.0, 1.0, [](double u, double v) { return glm::dvec3(u, v, 0.2 * u * v); },
      Diagonal::Backward);
  Shell s = Shell::build(m, 1, 1);
  ASSERT_EQ(s.adjacency.ringSize(0), 2u);
  expectValidFrames(s);
  EXPECT_EQ(s.fallbacks.total(), 0u);
}

TEST(FramesRobustness, GrazingRaysStayUnit) {
  Shell s = Shell::build(
      gridPair(6, 6, 1.0, 1.0,
               [](double u, double v) { return glm::dvec3(u, v, 0.3 * std::sin(3 * u)); }),
      1, 1);
  for (double deg : {80.0, 89.0, 89.9, 89.999}) {
    double a = glm::radians(deg);
    glm::dvec3 rbar(std::sin(a), 0.0, -std::cos(a));
    for (const Frame& f : s.frames) {
      glm::dvec3 r = transformRay(f, rbar);
      ASSERT_TRUE(finite(r));
      EXPECT_NEAR(glm::length(r), 1.0, 1e-12);
      // The angle to the surface is kept (paper Sect. 3.1).
      EXPECT_NEAR(glm::dot(r, f.n), rbar.z, 1e-12);
    }
  }
}

TEST(FramesRobustness, HugeCoordinatesAndScales) {
  auto map = [](double u, double v) { return glm::dvec3(u, v, 0.25 * std::sin(2 * u) * v); };
  MeshPair base = gridPair(8, 8, 2.0, 2.0, map);
  Shell s0 = Shell::build(base, 1, 1);
  for (double scale : {1e-3, 1.0, 1e5}) {
    MeshPair m = base;
    for (auto& p : m.curved) p = p * scale + glm::dvec3(1e6, -1e6, 5e5);
    for (auto& p : m.flat) p = glm::dvec3(p.x * scale + 1e6, p.y * scale - 1e6, 0.0);
    Shell s = Shell::build(m, 1, 1);
    expectValidFrames(s);
    EXPECT_EQ(s.fallbacks.total(), 0u) << "scale " << scale;
    double worst = 0;
    for (std::size_t v = 0; v < base.curved.size(); ++v)
      worst = std::max(worst, glm::length(s.frames[v].x - s0.frames[v].x) +
                                  glm::length(s.frames[v].n - s0.frames[v].n));
    // Offsets of 1e6 at scale 1e-3 leave ~1e-7 relative precision in the edges.
    EXPECT_LE(worst, scale < 1 ? 1e-5 : 1e-9) << "scale " << scale;
  }
}

TEST(FramesRobustness, RandomFoldsStayFinite) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    MeshPair m = gridPair(5, 5, 1.0, 1.0, plane, Diagonal::Alternating);
    double amp = trial < 100 ? 0.2 : 2.0;  // mild noise, then crumpled sheets with folds
    for (auto& p : m.curved) p += amp * glm::dvec3(uni(rng), uni(rng), uni(rng));
    if (trial % 7 == 0) m.curved[7] = m.curved[8];    // a zero-area face
    if (trial % 11 == 0) m.curved[12] = m.curved[6];  // another coincidence
    Shell s = Shell::build(m, 1, 1);
    expectValidFrames(s);
    for (std::uint32_t f = 0; f < m.faces.size(); ++f) {
      const Face& face = m.faces[f];
      for (glm::dvec3 w :
           {glm::dvec3(1.0 / 3), glm::dvec3(0.5, 0.5, 0.0), glm::dvec3(0.1, 0.1, 0.8)}) {
        glm::dvec3 fn = faceNormal(m.curved[face[0]], m.curved[face[1]], m.curved[face[2]]);
        Frame cp = interpolateFrame(s.frames[face[0]], s.frames[face[1]], s.frames[face[2]], w, fn,
                                    nullptr);
        glm::dvec3 r = transformRay(cp, glm::normalize(glm::dvec3(0.3, -0.2, -1.0)));
        ASSERT_TRUE(finite(r)) << "trial " << trial;
        ASSERT_NEAR(glm::length(r), 1.0, 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace thinvol
