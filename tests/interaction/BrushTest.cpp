// The brush law of spec §4 against a direct formula, its edge cases, and the
// k-d tree index against brute force on many random pointers.
#include "interaction/Brush.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "TestMeshes.hpp"
#include "interaction/Pointer.hpp"

namespace thinvol::interaction {
namespace {

// Spec §4 written differently from the library (angle via the cross
// product, no projection): a = |v| cos θ, ρ = |v × d̂|.
struct Direct {
  bool inside = false;
  double weight = 0.0, margin = 0.0;  // margin: |ρ - r_a|, distance to the boundary
};
Direct directLaw(const PointerRay& ray, const BrushShape& shape, const glm::dvec3& p) {
  glm::dvec3 dn = ray.direction / glm::length(ray.direction);
  glm::dvec3 v = p - ray.origin;
  double a = glm::dot(v, dn), rho = glm::length(glm::cross(v, dn));
  bool cone = shape.kind == BrushShape::Kind::Cone;
  double ra = cone ? a * std::tan(shape.angleDegrees * std::numbers::pi / 180.0) : shape.radius;
  Direct d;
  d.margin = std::abs(rho - ra);
  d.inside = (cone ? a > 0.0 : a >= 0.0) && rho <= ra;
  if (d.inside) d.weight = std::exp(-2.0 * (rho / ra) * (rho / ra));
  return d;
}

glm::dvec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return glm::normalize(glm::dvec3(n(rng), n(rng), n(rng)));
}

// A random point near the brush: depth in [-0.1, 2] x scale, offset up to
// 1.5 r_a, so that about half are inside.
glm::dvec3 pointNearBrush(std::mt19937& rng, const PointerRay& ray, const BrushShape& shape,
                          double scale) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  glm::dvec3 d = glm::normalize(ray.direction);
  double a = scale * (2.1 * u(rng) - 0.1);
  double ra = shape.kind == BrushShape::Kind::Cone
                  ? std::abs(a) * std::tan(glm::radians(shape.angleDegrees))
                  : shape.radius;
  glm::dvec3 perp = glm::normalize(glm::cross(d, randomUnit(rng)));
  return ray.origin + a * d + 1.5 * ra * u(rng) * perp;
}

void checkAgainstDirect(BrushShape::Kind kind, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int inside = 0, checked = 0;
  for (int c = 0; c < 200; ++c) {
    PointerRay ray{glm::dvec3(u(rng), u(rng), u(rng)) * 100.0 - 50.0,
                   randomUnit(rng) * (0.1 + 10.0 * u(rng))};  // direction need not be unit
    BrushShape shape;
    shape.kind = kind;
    shape.angleDegrees = 0.5 + 40.0 * u(rng);
    shape.radius = 0.5 + 20.0 * u(rng);
    for (int k = 0; k < 50; ++k) {
      glm::dvec3 p = pointNearBrush(rng, ray, shape, 100.0);
      Direct want = directLaw(ray, shape, p);
      if (want.margin < 1e-9 * 100.0) continue;  // on the boundary up to rounding
      double got = brushWeight(ray, shape, p);
      ++checked;
      inside += want.inside;
      ASSERT_EQ(got > 0.0, want.inside) << "case " << c << " point " << k;
      EXPECT_NEAR(got, want.weight, 1e-6);
    }
  }
  EXPECT_GT(inside, checked / 5);
  EXPECT_LT(inside, checked * 4 / 5);
}

TEST(BrushLaw, ConeMatchesDirectFormula) {
  checkAgainstDirect(BrushShape::Kind::Cone, 11);
}
TEST(BrushLaw, CylinderMatchesDirectFormula) {
  checkAgainstDirect(BrushShape::Kind::Cylinder, 12);
}

TEST(BrushLaw, ConeRadiusGrowsWithDepth) {
  // 45°: r_a = a. Pointer straight down from z = 10.
  PointerRay ray{{0, 0, 10}, {0, 0, -2}};
  BrushShape cone;
  cone.angleDegrees = 45.0;
  EXPECT_NEAR(brushWeight(ray, cone, {3, 0, 5}), std::exp(-2.0 * 0.36), 1e-12);  // a = 5, ρ = 3
  EXPECT_NEAR(brushWeight(ray, cone, {0, 3, 1}), std::exp(-2.0 / 9.0), 1e-12);   // a = 9
  EXPECT_EQ(brushWeight(ray, cone, {6, 0, 5}), 0.0);  // ρ > r_a at a = 5 ...
  EXPECT_GT(brushWeight(ray, cone, {6, 0, 0}), 0.0);  // ... but inside deeper, at a = 10
  EXPECT_EQ(brushWeight(ray, cone, {0, 0, 0}), 1.0);  // on the axis: w = 1
  cone.angleDegrees = 10.0;                           // the same point, a narrower cone: outside
  EXPECT_EQ(brushWeight(ray, cone, {3, 0, 5}), 0.0);
}

TEST(BrushLaw, ApexAndBehind) {
  PointerRay ray{{1, 2, 3}, {0, 1, 0}};
  BrushShape cone, cyl;
  cyl.kind = BrushShape::Kind::Cylinder;
  cyl.radius = 0.5;
  // The apex (a = 0, r_a = 0) is outside the cone; no 0/0.
  EXPECT_EQ(brushWeight(ray, cone, {1, 2, 3}), 0.0);
  // The cylinder starts at the pointer's plane: a = 0 is inside.
  EXPECT_EQ(brushWeight(ray, cyl, {1, 2, 3}), 1.0);
  EXPECT_NEAR(brushWeight(ray, cyl, {1.25, 2, 3}), std::exp(-0.5), 1e-15);
  // Behind the pointer: outside for both.
  EXPECT_EQ(brushWeight(ray, cone, {1, 1, 3}), 0.0);
  EXPECT_EQ(brushWeight(ray, cyl, {1, 1.999, 3}), 0.0);
  EXPECT_EQ(brushWeight(ray, cyl, {1.6, 2.5, 3}), 0.0);  // ρ = 0.6 > 0.5
  // The boundary itself is inside (ρ <= r_a), with w = e^-2.
  EXPECT_EQ(brushWeight(ray, cyl, {1.5, 7, 3}), std::exp(-2.0));
}

TEST(BrushLaw, DegenerateShapesSelectNothing) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  PointerRay ray{{0, 0, 1}, {0, 0, -1}};
  const glm::dvec3 onAxis(0, 0, 0);
  for (double angle : {0.0, -1.0, 90.0, 120.0, nan, inf}) {
    BrushShape cone;
    cone.angleDegrees = angle;
    EXPECT_EQ(brushWeight(ray, cone, onAxis), 0.0) << angle;
  }
  for (double radius : {0.0, -1.0, nan, inf}) {
    BrushShape cyl;
    cyl.kind = BrushShape::Kind::Cylinder;
    cyl.radius = radius;
    EXPECT_EQ(brushWeight(ray, cyl, onAxis), 0.0) << radius;
  }
  BrushShape cone;
  for (glm::dvec3 dir : {glm::dvec3(0.0), glm::dvec3(nan, 0, 0), glm::dvec3(inf, 0, -1)})
    EXPECT_EQ(brushWeight({{0, 0, 1}, dir}, cone, onAxis), 0.0);

  BrushIndex index({{0, 0, 0}, {1, 0, 0}});
  BrushShape zero;
  zero.angleDegrees = 0.0;
  EXPECT_TRUE(index.evaluate(ray, zero).empty());
  zero.kind = BrushShape::Kind::Cylinder;
  zero.radius = 0.0;
  EXPECT_TRUE(index.evaluate(ray, zero).empty());
}

TEST(BrushLaw, PointerParallelToThePanel) {
  // Spec §2: M_flat in z = 0. A pointer in the panel's plane and one just
  // above it, both along +x: the law in 3-D needs no special case.
  MeshPair grid =
      test::gridPair(60, 40, 3.0, 2.0, [](double u, double v) { return glm::dvec3(u, v, 0.0); });
  BrushIndex index(grid.flat);
  BrushShape cone;
  cone.angleDegrees = 10.0;
  for (double height : {0.0, 0.05}) {
    PointerRay ray{{-0.5, 1.0, height}, {1, 0, 0}};
    auto got = index.evaluate(ray, cone);
    ASSERT_FALSE(got.empty());
    std::size_t k = 0;
    for (std::uint32_t v = 0; v < grid.flat.size(); ++v) {
      Direct want = directLaw(ray, cone, grid.flat[v]);
      if (!want.inside) continue;
      ASSERT_LT(k, got.size());
      EXPECT_EQ(got[k].vertex, v);
      EXPECT_NEAR(got[k].weight, want.weight, 1e-6);
      ++k;
    }
    EXPECT_EQ(k, got.size());
  }
}

// Random panels (planar, and with some relief so that nothing relies on
// z == 0) and random pointers of every kind: index == brute force, exactly.
TEST(BrushIndex, EqualsBruteForceOnRandomPointers) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int nonEmpty = 0, cases = 0;
  for (int mesh = 0; mesh < 4; ++mesh) {
    const double width = mesh % 2 ? 1000.0 : 3.0;  // mm-sized panels and unit ones
    const double relief = mesh >= 2 ? 0.02 * width : 0.0;
    std::vector<glm::dvec3> flat;
    for (int k = 0; k < 6000; ++k)
      flat.emplace_back(width * u(rng), 0.7 * width * u(rng), relief * (u(rng) - 0.5));
    BrushIndex index(flat);
    ASSERT_EQ(index.vertexCount(), flat.size());
    for (int c = 0; c < 400; ++c) {
      PointerRay ray;
      glm::dvec3 target(width * u(rng), 0.7 * width * u(rng), 0.0);
      switch (c % 4) {
        case 0:  // from above, 0.1 .. 1 panel widths away
          ray.origin = target + randomUnit(rng) * width * (0.1 + 0.9 * u(rng));
          ray.origin.z = std::abs(ray.origin.z);
          ray.direction = target - ray.origin;
          break;
        case 1:  // from below
          ray.origin = target + glm::dvec3(0, 0, -width * (0.05 + u(rng)));
          ray.direction = target - ray.origin + randomUnit(rng) * 0.3 * width;
          break;
        case 2:  // grazing: nearly or exactly parallel to the panel
          ray.origin = glm::dvec3(-0.1 * width, target.y, (u(rng) - 0.5) * 0.05 * width);
          ray.direction = glm::dvec3(1.0, u(rng) - 0.5, c % 8 == 2 ? 0.0 : 0.02 * (u(rng) - 0.5));
          break;
        default:  // anywhere, any direction
          ray.origin = glm::dvec3(u(rng), u(rng), u(rng) - 0.5) * width * 1.5;
          ray.direction = randomUnit(rng);
      }
      BrushShape shape;
      if (c % 3 == 2) {
        shape.kind = BrushShape::Kind::Cylinder;
        shape.radius = width * (0.002 + 0.1 * u(rng) * u(rng));
      } else {
        shape.angleDegrees = 0.5 + 20.0 * u(rng) * u(rng);
      }
      auto fast = index.evaluate(ray, shape);
      auto slow = index.evaluateBruteForce(ray, shape);
      ++cases;
      nonEmpty += !slow.empty();
      ASSERT_EQ(fast.size(), slow.size()) << "mesh " << mesh << " case " << c;
      for (std::size_t k = 0; k < fast.size(); ++k) {
        ASSERT_EQ(fast[k].vertex, slow[k].vertex);
        ASSERT_EQ(fast[k].weight, slow[k].weight);
        ASSERT_EQ(fast[k].weight, brushWeight(ray, shape, flat[fast[k].vertex]));
      }
    }
  }
  EXPECT_GT(nonEmpty, cases / 2);
}

TEST(BrushIndex, EmptyAndTinyPanels) {
  BrushIndex none({});
  EXPECT_TRUE(none.evaluate({}, {}).empty());
  BrushIndex one({{0, 0, 0}});
  auto w = one.evaluate({{0, 0, 1}, {0, 0, -1}}, {});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].weight, 1.0);
}

TEST(BrushIndex, BenchmarkRuns) {
  double ms = measureBrushMilliseconds(2000, 3);
  EXPECT_TRUE(std::isfinite(ms));
  EXPECT_GE(ms, 0.0);
}

TEST(Pointer, CursorRayIsTheCameraRay) {
  Camera cam;
  cam.width = 300;
  cam.height = 200;
  cam.eye = {0.3, -0.2, 2.0};
  for (Camera::Kind kind : {Camera::Kind::Perspective, Camera::Kind::Orthographic}) {
    cam.kind = kind;
    PointerRay p = pointerFromCursor(cam, 10.5, 20.5);
    Ray r = cam.pixelRay(10, 20);
    EXPECT_EQ(p.origin, r.origin);
    EXPECT_EQ(p.direction, r.direction);
    // Through a point wherever the cursor sits on its image.
    glm::dvec3 q(0.2, 0.1, 0.0);
    glm::dvec2 px = cam.project(q);
    PointerRay through = pointerFromCursor(cam, px.x, px.y);
    glm::dvec3 v = q - through.origin;
    EXPECT_LT(glm::length(glm::cross(v, glm::normalize(through.direction))), 1e-12);
  }
}

TEST(Pointer, ScreenCircleBrushHasThatRadiusOnScreen) {
  Camera cam;
  cam.width = 400;
  cam.height = 300;
  cam.eye = {0, 0, 3};
  const double r = 25.0, cx = 200.0, cy = 150.0;
  for (Camera::Kind kind : {Camera::Kind::Perspective, Camera::Kind::Orthographic}) {
    cam.kind = kind;
    cam.orthoWidth = 2.0;
    cam.orthoHeight = 1.5;  // square pixels
    BrushShape shape = brushForScreenCircle(cam, r);
    PointerRay centre = pointerFromCursor(cam, cx, cy);
    // A point on the ray r pixels right of the cursor is on the boundary:
    // weight e^-2, as far as rounding lets the boundary test go.
    for (double t : {1.0, 3.0}) {
      Ray edge = cam.rayThrough(cx + r * (1.0 - 1e-9), cy);
      EXPECT_NEAR(brushWeight(centre, shape, edge.origin + t * edge.direction), std::exp(-2.0),
                  1e-6);
      Ray out = cam.rayThrough(cx + r * 1.01, cy);
      EXPECT_EQ(brushWeight(centre, shape, out.origin + t * out.direction), 0.0);
    }
  }
  EXPECT_EQ(brushWeight({}, brushForScreenCircle(cam, -1.0), {0, 0, -1}), 0.0);
}

TEST(Pointer, PoseMappedIntoThePanelSelectsTheSame) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int c = 0; c < 20; ++c) {
    glm::dmat3 rot = test::randomRotation(rng);
    double scale = 0.5 + u(rng) * 0.3 + 0.5;
    glm::dmat4 T(glm::dmat3(rot * scale));
    T[3] = glm::dvec4(u(rng), u(rng), u(rng), 1.0);
    PointerRay world{{u(rng), u(rng), 2.0}, randomUnit(rng)};
    PointerRay panel = pointerFromPose(T, world.origin, world.direction);
    BrushShape shape;
    shape.angleDegrees = 20.0;
    for (int k = 0; k < 50; ++k) {
      glm::dvec3 p = pointNearBrush(rng, world, shape, 2.0);
      glm::dvec3 q = glm::dvec3(T * glm::dvec4(p, 1.0));
      Direct want = directLaw(world, shape, p);
      if (want.margin < 1e-9) continue;
      EXPECT_NEAR(brushWeight(panel, shape, q), want.weight, 1e-9);
    }
  }
}

// The ray's hit on z = 0 against the plane's equation, for random rays in
// front of, behind and along the plane, at any direction length.
TEST(Pointer, HitOnThePlaneZ0) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (int c = 0; c < 200; ++c) {
    const PointerRay ray{{u(rng), u(rng), 2.0 * u(rng)},
                         randomUnit(rng) * (0.01 + 100.0 * (u(rng) + 1.0))};
    const auto h = hitPlaneZ0(ray);
    const double t = -ray.origin.z / ray.direction.z;  // the ray's parameter at z = 0
    ASSERT_EQ(h.has_value(), t > 0.0) << c;
    if (!h) continue;
    ++hits;
    EXPECT_EQ(h->z, 0.0);
    const glm::dvec3 want = ray.origin + t * ray.direction;
    EXPECT_NEAR(h->x, want.x, 1e-9);
    EXPECT_NEAR(h->y, want.y, 1e-9);
  }
  EXPECT_GT(hits, 50);
  EXPECT_LT(hits, 150);
  // Along the plane, away from it, from on it, and not finite: no hit.
  EXPECT_FALSE(hitPlaneZ0({{0, 0, 1}, {1, 0, 0}}));
  EXPECT_FALSE(hitPlaneZ0({{0, 0, 1}, {1000, 0, 1e-10}}));
  EXPECT_FALSE(hitPlaneZ0({{0, 0, 1}, {0, 0, 1}}));
  EXPECT_FALSE(hitPlaneZ0({{0, 0, 0}, {0, 0, -1}}));
  EXPECT_FALSE(hitPlaneZ0({{0, 0, 1}, {0, 0, std::numeric_limits<double>::quiet_NaN()}}));
  const auto h = hitPlaneZ0({{1, 2, 3}, {0, 0, -1e-3}});
  ASSERT_TRUE(h);
  EXPECT_EQ(*h, glm::dvec3(1, 2, 0));
}

}  // namespace
}  // namespace thinvol::interaction
