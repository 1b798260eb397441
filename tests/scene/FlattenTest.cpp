// Flattening (LSCM, ARAP) against analytic oracles: developable sheets come
// out as their exact unrolling, a plane as itself, a spherical cap without
// flips and with bounded distortion; output conventions of spec §2.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "TestMeshes.hpp"
#include "scene/Flatten.hpp"
#include "scene/Phantoms.hpp"
#include "scene/Shell.hpp"

namespace thinvol {
namespace {

using test::gridPair;

FlattenResult flattenOrDie(const MeshPair& m, FlattenMethod method) {
  FlattenOptions o;
  o.method = method;
  auto r = flattenMesh(m.curved, m.faces, o, "test");
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message());
  return r.ok() ? *r : FlattenResult{};
}

DistortionStats distortionOf(const MeshPair& m, const FlattenResult& r) {
  return measureDistortion(MeshPair{m.curved, r.flat, m.faces});
}

double area3(const std::vector<glm::dvec3>& p, const std::vector<Face>& faces) {
  double a = 0.0;
  for (const Face& f : faces)
    a += 0.5 * glm::length(glm::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]));
  return a;
}

// Largest distance between a and b after the best rigid motion in the plane
// (2-D Procrustes: centroids, then the rotation maximising the alignment).
double rigidMismatch(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
  glm::dvec2 ca(0.0), cb(0.0);
  for (std::size_t i = 0; i < a.size(); ++i) ca += glm::dvec2(a[i]), cb += glm::dvec2(b[i]);
  ca /= double(a.size());
  cb /= double(b.size());
  double sDot = 0.0, sCross = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    glm::dvec2 p = glm::dvec2(a[i]) - ca, q = glm::dvec2(b[i]) - cb;
    sDot += glm::dot(p, q);
    sCross += p.x * q.y - p.y * q.x;
  }
  double t = std::atan2(sCross, sDot), c = std::cos(t), s = std::sin(t);
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    glm::dvec2 p = glm::dvec2(a[i]) - ca, q = glm::dvec2(b[i]) - cb;
    glm::dvec2 rp(c * p.x - s * p.y, s * p.x + c * p.y);
    worst = std::max(worst, glm::length(rp - q));
  }
  return worst;
}

void expectConventions(const MeshPair& m, const FlattenResult& r) {
  ASSERT_EQ(r.flat.size(), m.curved.size());
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::dvec3& p : r.flat) {
    EXPECT_EQ(p.z, 0.0);
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  EXPECT_EQ(lo.x, 0.0);
  EXPECT_EQ(lo.y, 0.0);
  EXPECT_NEAR(area3(r.flat, m.faces), area3(m.curved, m.faces), 1e-9 * area3(m.curved, m.faces));
}

TEST(Flatten, ScrollUnrollsExactly) {
  auto phantom = makePhantom("scroll");
  ASSERT_TRUE(phantom.ok());
  const MeshPair& m = phantom->mesh;
  glm::dvec3 lo, hi;
  boundingBox(m.flat, lo, hi);
  const double length = hi.x - lo.x;
  for (FlattenMethod method : {FlattenMethod::Arap, FlattenMethod::Lscm}) {
    SCOPED_TRACE(method == FlattenMethod::Arap ? "arap" : "lscm");
    FlattenResult r = flattenOrDie(m, method);
    expectConventions(m, r);
    DistortionStats d = distortionOf(m, r);
    EXPECT_LT(d.edgeRmsRelative, method == FlattenMethod::Arap ? 0.005 : 0.02);
    EXPECT_EQ(d.flippedFaces, 0u);
    // The mesh is a strip of planar rectangles (a developable sheet): both
    // methods find its unrolling to rounding. Measured: RMS < 1e-9.
    EXPECT_LT(d.edgeRmsRelative, 1e-7);
    // The phantom's own M_flat uses the exact arc length where the mesh's
    // edges are chords (3.7e-4 shorter at r = 16 mm): equal up to a rigid
    // motion within that.
    EXPECT_LT(rigidMismatch(r.flat, m.flat), 1e-3 * length);
    // Turned onto its smallest bounding rectangle, landscape, vertex 0 (u = 0)
    // at the lower left, the unrolling lies as the phantom's M_flat does:
    // equal up to translation.
    double worst = 0.0;
    for (std::size_t v = 0; v < m.flat.size(); ++v)
      worst = std::max(worst, glm::length((r.flat[v] - r.flat[0]) - (m.flat[v] - m.flat[0])));
    EXPECT_LT(worst, 1e-3 * length);
  }
}

TEST(Flatten, DomeWithoutFlipsAndBoundedDistortion) {
  auto phantom = makePhantom("dome");
  ASSERT_TRUE(phantom.ok());
  const MeshPair& m = phantom->mesh;
  // Bounds a little above what was measured (ARAP: edge RMS 2.51 %, area
  // ratio 0.934..1.107, angles mean 0.99, max 3.05 degrees; LSCM: 4.45 %,
  // 0.856..1.187, mean 0.083, max 0.22 degrees).
  FlattenResult arap = flattenOrDie(m, FlattenMethod::Arap);
  expectConventions(m, arap);
  DistortionStats a = distortionOf(m, arap);
  EXPECT_EQ(a.flippedFaces, 0u);
  EXPECT_LT(a.edgeRmsRelative, 0.03);
  EXPECT_GT(a.areaRatioMin, 0.9);
  EXPECT_LT(a.areaRatioMax, 1.12);
  EXPECT_LT(a.angleMaxDeg, 4.0);
  EXPECT_TRUE(arap.converged);
  // The dome's grid is a square in (u, v): its flattening is turned square
  // to the axes (not 45 degrees), vertex 0 at the lower left as in M_flat.
  glm::dvec3 lo, hi;
  boundingBox(arap.flat, lo, hi);
  EXPECT_LT((hi.x - lo.x) * (hi.y - lo.y), 1.1 * area3(m.curved, m.faces));
  EXPECT_LT(glm::length(arap.flat[0] - lo), 0.05 * (hi.x - lo.x));

  FlattenResult lscm = flattenOrDie(m, FlattenMethod::Lscm);
  expectConventions(m, lscm);
  DistortionStats l = distortionOf(m, lscm);
  EXPECT_EQ(l.flippedFaces, 0u);
  EXPECT_LT(l.edgeRmsRelative, 0.05);
  EXPECT_GT(l.areaRatioMin, 0.83);
  EXPECT_LT(l.areaRatioMax, 1.2);
  EXPECT_LT(l.angleMaxDeg, 0.5);
  // ARAP trades angles for lengths: it must beat LSCM on lengths.
  EXPECT_LT(a.edgeRmsRelative, l.edgeRmsRelative);
}

// Property test: a random planar mesh in a random pose flattens to itself
// up to a rigid motion; a cylinder patch (developable) to its unrolling.
TEST(Flatten, PlaneAndCylinderInRandomPoses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (int trial = 0; trial < 8; ++trial) {
    glm::dmat3 rot = test::randomRotation(rng);
    glm::dvec3 shift(jitter(rng) * 100, jitter(rng) * 100, jitter(rng) * 100);
    bool plane = trial % 2 == 0;
    MeshPair m = gridPair(
        12, 9, 24.0, 15.0,
        [&](double u, double v) {
          glm::dvec3 p = plane
                             ? glm::dvec3(u + jitter(rng), v + jitter(rng), 0.0)
                             : glm::dvec3(10.0 * std::cos(u / 10.0), 10.0 * std::sin(u / 10.0), v);
          return rot * p + shift;
        },
        test::Diagonal::Alternating);
    for (FlattenMethod method : {FlattenMethod::Arap, FlattenMethod::Lscm}) {
      FlattenResult r = flattenOrDie(m, method);
      expectConventions(m, r);
      DistortionStats d = distortionOf(m, r);
      EXPECT_LT(d.edgeRmsRelative, 1e-9) << trial;
      EXPECT_LT(d.angleMaxDeg, 1e-6) << trial;
      EXPECT_EQ(d.flippedFaces, 0u);
    }
  }
}

TEST(Flatten, ArapStopsAtTheCap) {
  auto phantom = makePhantom("dome");
  ASSERT_TRUE(phantom.ok());
  FlattenOptions o;
  o.maxIterations = 3;
  auto r = flattenMesh(phantom->mesh.curved, phantom->mesh.faces, o, "dome");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->iterations, 3);
  EXPECT_FALSE(r->converged);
}

TEST(Flatten, RefusesWhatIsNotADisc) {
  // A closed tetrahedron, two separate triangles, an annulus (two loops).
  std::vector<glm::dvec3> tet = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::vector<Face> tetFaces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  auto r = flattenMesh(tet, tetFaces, {}, "tet.obj");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::BadInput);
  EXPECT_NE(r.error().message().find("closed"), std::string::npos) << r.error().message();

  std::vector<glm::dvec3> two = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}};
  r = flattenMesh(two, {{0, 1, 2}, {3, 4, 5}}, {}, "two.obj");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("2 boundary loops"), std::string::npos) << r.error().message();

  std::vector<glm::dvec3> ring;
  std::vector<Face> ringFaces;
  auto id = [](int i, int j) { return std::uint32_t(j * 8 + i % 8); };
  for (int j = 0; j <= 2; ++j)
    for (int i = 0; i < 8; ++i) {
      double a = 2.0 * std::numbers::pi * i / 8.0;
      ring.emplace_back((1.0 + 0.5 * j) * std::cos(a), (1.0 + 0.5 * j) * std::sin(a), 0.0);
    }
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 8; ++i) {
      ringFaces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      ringFaces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  r = flattenMesh(ring, ringFaces, {}, "ring.obj");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("2 boundary loops"), std::string::npos) << r.error().message();
  ring.emplace_back(9.0, 9.0, 9.0);  // and one vertex no face uses
  r = flattenMesh(ring, ringFaces, {}, "ring.obj");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("used by no face"), std::string::npos) << r.error().message();

  r = flattenMesh(tet, {{0, 1, 7}}, {}, "bad.obj");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("refers to vertex 7"), std::string::npos);
}

TEST(Flatten, DistortionOracles) {
  MeshPair m = gridPair(4, 3, 4.0, 3.0, [](double u, double v) { return glm::dvec3(u, v, 0.0); });
  m.flat = m.curved;
  DistortionStats same = measureDistortion(m);
  EXPECT_EQ(same.edgeRmsRelative, 0.0);
  EXPECT_DOUBLE_EQ(same.areaRatioMin, 1.0);
  EXPECT_DOUBLE_EQ(same.areaRatioMax, 1.0);
  EXPECT_EQ(same.angleMaxDeg, 0.0);
  EXPECT_EQ(same.flippedFaces, 0u);
  for (const glm::vec4& c : distortionOverlay(m)) EXPECT_EQ(c, glm::vec4(0.0f));

  for (auto& p : m.flat) p *= 2.0;  // twice as long, four times the area
  DistortionStats big = measureDistortion(m);
  EXPECT_NEAR(big.edgeRmsRelative, 1.0, 1e-12);
  EXPECT_NEAR(big.areaRatioMin, 4.0, 1e-12);
  EXPECT_NEAR(big.areaRatioMax, 4.0, 1e-12);
  EXPECT_LT(big.angleMaxDeg, 1e-9);
  for (const glm::vec4& c : distortionOverlay(m)) {
    EXPECT_NEAR(c.a, 0.6f, 1e-6f);  // saturated stretch: red at alpha 0.6
    EXPECT_NEAR(c.r, 0.6f, 1e-6f);
    EXPECT_NEAR(c.b, 0.0f, 1e-6f);
  }
  for (auto& p : m.flat) p.x = -p.x;  // mirrored: every face flipped
  EXPECT_EQ(measureDistortion(m).flippedFaces, m.faces.size());
}

// Closing data for the issue: distortion and time per phantom and method.
TEST(Flatten, PhantomFigures) {
  for (const std::string& name : phantomNames()) {
    auto phantom = makePhantom(name);
    ASSERT_TRUE(phantom.ok());
    DistortionStats given = measureDistortion(phantom->mesh);
    std::printf("%-8s own  edge RMS %.3g %%, area %.4f..%.4f, angle mean %.3f max %.3f deg\n",
                name.c_str(), 100 * given.edgeRmsRelative, given.areaRatioMin, given.areaRatioMax,
                given.angleMeanDeg, given.angleMaxDeg);
    for (FlattenMethod method : {FlattenMethod::Arap, FlattenMethod::Lscm}) {
      auto t0 = std::chrono::steady_clock::now();
      FlattenResult r = flattenOrDie(phantom->mesh, method);
      double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      DistortionStats d = distortionOf(phantom->mesh, r);
      std::printf(
          "%-8s %-4s edge RMS %.3g %%, area %.4f..%.4f, angle mean %.3f max %.3f deg, "
          "flips %zu, %d iterations, %.0f ms (%zu vertices)\n",
          name.c_str(), method == FlattenMethod::Arap ? "arap" : "lscm", 100 * d.edgeRmsRelative,
          d.areaRatioMin, d.areaRatioMax, d.angleMeanDeg, d.angleMaxDeg, d.flippedFaces,
          r.iterations, ms, r.flat.size());
      EXPECT_EQ(d.flippedFaces, 0u) << name;
    }
  }
}

}  // namespace
}  // namespace thinvol
