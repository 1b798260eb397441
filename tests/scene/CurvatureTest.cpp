// Principal curvatures and the ray-crossing test (paper Sect. 7) on analytic
// surfaces: cylinders (both orientations), a sphere, a plane.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "TestMeshes.hpp"
#include "scene/Curvature.hpp"
#include "scene/Shell.hpp"

namespace thinvol {
namespace {

using test::gridPair;

constexpr double kR = 20.0;

// A quarter cylinder of radius kR about the z axis, grid (nu, nv). inward:
// the normal ∂S/∂u × ∂S/∂v points to the axis (the front side is concave).
MeshPair cylinder(bool inward, int nu = 40, int nv = 12,
                  test::Diagonal d = test::Diagonal::Forward) {
  const double arc = 0.5 * 3.14159265358979 * kR;
  return gridPair(
      nu, nv, arc, 30.0,
      [&](double u, double v) {
        double a = u / kR;
        return inward ? glm::dvec3(kR * std::cos(a), -kR * std::sin(a), v)
                      : glm::dvec3(kR * std::cos(a), kR * std::sin(a), v);
      },
      d);
}

// At least `mi` columns / `mj` rows away from the boundary.
bool interior(std::size_t v, int nu, int nv, int mi, int mj) {
  int i = int(v % (nu + 1)), j = int(v / (nu + 1));
  return i >= mi && i <= nu - mi && j >= mj && j <= nv - mj;
}

// Where the estimate is exact on the cylinder: vertices whose 1-ring has
// exact (radial) normals. At the two straight edges (u = 0 and u = arc) the
// angle-weighted normal leans inwards by half an edge angle, so the rendered
// rays of the outermost column turn half as fast (they do cross at 2R, which
// the estimate reports) and those of the next column three quarters as
// fast; the curved edges (z = min, max) keep exact normals by symmetry.
bool exactOnCylinder(std::size_t v, int nu, int nv) {
  return interior(v, nu, nv, 2, 0);
}

TEST(Curvature, CylinderPrincipalCurvatures) {
  for (bool inward : {true, false})
    for (auto diag : {test::Diagonal::Forward, test::Diagonal::Alternating}) {
      Shell s = Shell::build(cylinder(inward, 40, 12, diag), 1.0, 1.0);
      auto k = principalCurvatures(s.mesh.curved, s.mesh.faces, s.normals);
      double worstInterior = 0.0, worstAll = 0.0;
      for (std::size_t v = 0; v < k.size(); ++v) {
        // Bending towards the normal is positive: +1/R inward, -1/R outward.
        double along = inward ? k[v].k1 : -k[v].k2;
        double across = inward ? k[v].k2 : k[v].k1;
        double err = std::max(std::abs(along * kR - 1.0), std::abs(across * kR));
        worstAll = std::max(worstAll, err);
        if (!exactOnCylinder(v, 40, 12)) continue;
        worstInterior = std::max(worstInterior, err);
        // The curved direction is the circle's tangent (no z component).
        glm::dvec3 d = inward ? k[v].d1 : k[v].d2;
        EXPECT_LT(std::abs(d.z), 1e-6) << v;
      }
      // Measured: ~1e-12 where the normals are exact (by symmetry); the
      // outermost columns report their rays' turning rate, 1/(2R).
      EXPECT_LT(worstInterior, 1e-9) << inward;
      EXPECT_LT(worstAll, 0.5 + 1e-9) << inward;
    }
}

// The oracle: on a cylinder of radius R whose normal points to the
// axis, exactly the vertices with front > R are flagged, whatever back is.
TEST(Curvature, CylinderCrossingFlagsExactlyFrontBeyondR) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> len(0.0, 2.0 * kR);
  Shell s = Shell::build(cylinder(true), 0.0, 0.0);
  auto k = principalCurvatures(s.mesh.curved, s.mesh.faces, s.normals);
  for (std::size_t v = 0; v < s.vertexCount(); ++v) {
    s.front[v] = len(rng);
    s.back[v] = 3.0 * kR;  // the convex side never crosses
  }
  auto flags = rayCrossingVertices(s, k);
  std::size_t flagged = 0, checked = 0;
  for (std::size_t v = 0; v < flags.size(); ++v) {
    bool beyond = s.front[v] > kR;
    // The two outermost columns at each straight edge: their rays cross
    // later (see exactOnCylinder); only front > R may be flagged there.
    if (!exactOnCylinder(v, 40, 12)) {
      EXPECT_TRUE(!flags[v] || beyond) << v;
      continue;
    }
    EXPECT_EQ(bool(flags[v]), beyond) << v << " front " << s.front[v];
    flagged += flags[v];
    ++checked;
  }
  EXPECT_GT(flagged, checked / 4);
  EXPECT_LT(flagged, 3 * checked / 4);

  // Outward normal: the concave side is the back.
  Shell o = Shell::build(cylinder(false), 0.0, 0.0);
  auto ko = principalCurvatures(o.mesh.curved, o.mesh.faces, o.normals);
  for (std::size_t v = 0; v < o.vertexCount(); ++v) {
    o.front[v] = 3.0 * kR;
    o.back[v] = v % 2 ? 1.1 * kR : 0.9 * kR;
  }
  auto fo = rayCrossingVertices(o, ko);
  for (std::size_t v = 0; v < fo.size(); ++v) {
    if (exactOnCylinder(v, 40, 12)) {
      EXPECT_EQ(bool(fo[v]), v % 2 == 1) << v;
    }
  }
}

TEST(Curvature, SphereAndPlane) {
  const double r = 15.0;
  // A cap of a sphere whose centre is on the +z side: bends towards +n.
  MeshPair cap = gridPair(16, 16, 16.0, 16.0, [&](double u, double v) {
    double x = u - 8.0, y = v - 8.0;
    return glm::dvec3(x, y, r - std::sqrt(r * r - x * x - y * y));
  });
  Shell s = Shell::build(cap, 1.0, 1.0);
  auto k = principalCurvatures(s.mesh.curved, s.mesh.faces, s.normals);
  for (std::size_t v = 0; v < k.size(); ++v) {
    if (!interior(v, 16, 16, 2, 2)) continue;
    EXPECT_NEAR(k[v].k1 * r, 1.0, 0.02) << v;
    EXPECT_NEAR(k[v].k2 * r, 1.0, 0.02) << v;
    EXPECT_GT(k[v].backFocal(), 1e300);  // the back is convex
  }
  MeshPair plane =
      gridPair(6, 5, 6.0, 5.0, [](double u, double v) { return glm::dvec3(u, v, 0.0); });
  Shell p = Shell::build(plane, 100.0, 100.0);
  auto kp = principalCurvatures(p.mesh.curved, p.mesh.faces, p.normals);
  for (const auto& c : kp) {
    EXPECT_EQ(c.k1, 0.0);
    EXPECT_EQ(c.k2, 0.0);
  }
  for (auto f : rayCrossingVertices(p, kp)) EXPECT_EQ(f, 0);
}

TEST(Curvature, ClampRemovesCrossingAndOverlayMarksIt) {
  Shell s = Shell::build(cylinder(true), 1.5 * kR, 0.5 * kR);
  auto k = principalCurvatures(s.mesh.curved, s.mesh.faces, s.normals);
  auto before = rayCrossingVertices(s, k);
  auto overlay = crossingOverlay(before);
  std::size_t flagged = 0;
  for (std::size_t v = 0; v < before.size(); ++v) {
    // 1.5 R: past R, not past the outermost column's 2R.
    EXPECT_EQ(before[v], exactOnCylinder(v, 40, 12) || v % 41 == 1 || v % 41 == 39) << v;
    EXPECT_EQ(overlay[v], before[v] ? glm::vec4(0.7f, 0.0f, 0.0f, 0.7f) : glm::vec4(0.0f));
    flagged += before[v];
  }
  EXPECT_EQ(clampRayCrossing(s, k), flagged);
  for (std::size_t v = 0; v < s.vertexCount(); ++v) {
    double expected = before[v] ? 0.9 / k[v].k1 : 1.5 * kR;
    EXPECT_NEAR(s.front[v], expected, 1e-12);
    EXPECT_EQ(s.back[v], 0.5 * kR);  // the convex side is left alone
  }
  auto after = rayCrossingVertices(s, k);
  for (auto f : after) EXPECT_EQ(f, 0);
  for (const glm::vec4& c : crossingOverlay(after)) EXPECT_EQ(c, glm::vec4(0.0f));
  EXPECT_EQ(clampRayCrossing(s, k), 0u);
}

}  // namespace
}  // namespace thinvol
