// Frames (paper Eqs. (1)-(7)): rigid invariance, analytic convergence on a
// cylinder, triangulation independence (the paper's Fig. 4), robustness.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "TestMeshes.hpp"
#include "scene/Frames.hpp"
#include "scene/Shell.hpp"

namespace thinvol {
namespace {

using test::angleBetween;
using test::Diagonal;
using test::gridPair;

// A bumpy, non-isometric sheet.
glm::dvec3 bumpy(double u, double v) {
  return {u + 0.15 * std::sin(2.0 * v), v + 0.1 * u * u, 0.3 * std::sin(u) * std::cos(1.5 * v)};
}

// The frame at a point inside face f with barycentrics w (what a fragment sees).
Frame frameAt(const Shell& s, std::uint32_t f, const glm::dvec3& w,
              FallbackCounts* counts = nullptr) {
  const Face& face = s.mesh.faces[f];
  glm::dvec3 fn =
      faceNormal(s.mesh.curved[face[0]], s.mesh.curved[face[1]], s.mesh.curved[face[2]]);
  return interpolateFrame(s.frames[face[0]], s.frames[face[1]], s.frames[face[2]], w, fn, counts);
}

TEST(Frames, OrthonormalRightHanded) {
  Shell s = Shell::build(gridPair(12, 9, 3.0, 2.0, bumpy), 1, 1);
  for (const Frame& f : s.frames) {
    EXPECT_NEAR(glm::length(f.x), 1.0, 1e-12);
    EXPECT_NEAR(glm::length(f.n), 1.0, 1e-12);
    EXPECT_NEAR(glm::dot(f.x, f.n), 0.0, 1e-12);
    EXPECT_NEAR(glm::determinant(f.matrix()), 1.0, 1e-12);
  }
  EXPECT_EQ(s.fallbacks.total(), 0u);
}

TEST(Frames, FlatIdentityGivesIdentityFrames) {
  // M_curv == M_flat: every C_v is the world basis and r = r̄ (Eq. (7)).
  Shell s = Shell::build(gridPair(
                             8, 8, 1.0, 1.0, [](double u, double v) { return glm::dvec3(u, v, 0); },
                             Diagonal::Alternating),
                         1, 1);
  for (const Frame& f : s.frames) {
    EXPECT_NEAR(glm::length(f.x - glm::dvec3(1, 0, 0)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(f.n - glm::dvec3(0, 0, 1)), 0.0, 1e-12);
  }
}

TEST(Frames, InvariantUnderRigidMotions) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> off(-1e3, 1e3), uni(0.0, 1.0);
  MeshPair base = gridPair(10, 8, 3.0, 2.0, bumpy);
  Shell s0 = Shell::build(base, 1, 1);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    glm::dmat3 R = test::randomRotation(rng);
    glm::dvec3 t(off(rng), off(rng), off(rng));
    MeshPair moved = base;
    for (auto& p : moved.curved) p = R * p + t;
    Shell s1 = Shell::build(moved, 1, 1);
    for (std::size_t v = 0; v < base.curved.size(); ++v) {
      worst = std::max(worst, glm::length(R * s0.frames[v].x - s1.frames[v].x));
      worst = std::max(worst, glm::length(R * s0.frames[v].n - s1.frames[v].n));
    }
    // Interpolated frames and transformed rays rotate with the mesh too.
    for (int k = 0; k < 20; ++k) {
      std::uint32_t f = std::uint32_t(uni(rng) * base.faces.size()) % base.faces.size();
      double a = uni(rng), b = uni(rng) * (1 - a);
      glm::dvec3 w(a, b, 1 - a - b);
      glm::dvec3 rbar = glm::normalize(glm::dvec3(uni(rng) - 0.5, uni(rng) - 0.5, -1.0));
      glm::dvec3 r0 = transformRay(frameAt(s0, f, w), rbar),
                 r1 = transformRay(frameAt(s1, f, w), rbar);
      worst = std::max(worst, glm::length(R * r0 - r1));
    }
  }
  RecordProperty("max_error", std::to_string(worst));
  EXPECT_LE(worst, 1e-9);
}

// A plane bent into a cylinder of radius R (an isometry): the analytic frame
// at (u, v) is {∂S/∂u, ∂S/∂v, n}.
constexpr double kRadius = 2.0;
glm::dvec3 cylinder(double u, double v) {
  return {kRadius * std::sin(u / kRadius), v, kRadius - kRadius * std::cos(u / kRadius)};
}
Frame cylinderFrame(double u) {
  Frame f;
  f.x = {std::cos(u / kRadius), 0, std::sin(u / kRadius)};
  f.y = {0, 1, 0};
  f.n = {-std::sin(u / kRadius), 0, std::cos(u / kRadius)};
  return f;
}

// Max angle between transformed rays and the analytic ones over interior points.
double cylinderRayError(int n) {
  const double lu = 4.0, lv = 2.0;
  Shell s = Shell::build(gridPair(2 * n, n, lu, lv, cylinder, Diagonal::Alternating), 1, 1);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  double worst = 0.0;
  for (std::uint32_t f = 0; f < s.mesh.faces.size(); ++f) {
    const Face& face = s.mesh.faces[f];
    for (int k = 0; k < 4; ++k) {
      double a = uni(rng), b = uni(rng) * (1 - a);
      glm::dvec3 w(a, b, 1 - a - b);
      glm::dvec3 pbar =
          w.x * s.mesh.flat[face[0]] + w.y * s.mesh.flat[face[1]] + w.z * s.mesh.flat[face[2]];
      // Interior only: boundary rings are one-sided and converge at first order.
      if (pbar.x < 0.25 * lu || pbar.x > 0.75 * lu || pbar.y < 0.25 * lv || pbar.y > 0.75 * lv)
        continue;
      glm::dvec3 rbar = glm::normalize(glm::dvec3(uni(rng) - 0.5, uni(rng) - 0.5, -1.0));
      glm::dvec3 r = transformRay(frameAt(s, f, w), rbar);
      glm::dvec3 exact = transformRay(cylinderFrame(pbar.x), rbar);
      worst = std::max(worst, angleBetween(r, exact));
    }
  }
  return worst;
}

TEST(Frames, CylinderConvergesWithRefinement) {
  std::vector<int> ns = {4, 8, 16, 32, 64};
  std::vector<double> err;
  for (int n : ns) err.push_back(cylinderRayError(n));
  std::string log;
  for (std::size_t i = 0; i < ns.size(); ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "n=%d err=%.3e", ns[i], err[i]);
    log += buf;
    if (i > 0) {
      double order = std::log2(err[i - 1] / err[i]);
      log += " order=" + std::to_string(order);
      EXPECT_LT(err[i], err[i - 1]);
    }
    log += "; ";
  }
  double order = std::log2(err[1] / err.back()) / double(ns.size() - 2);
  RecordProperty("convergence", log);
  RecordProperty("observed_order", std::to_string(order));
  std::printf("cylinder: %s mean order %.3f\n", log.c_str(), order);
  // Linear interpolation of smooth vertex frames: second order.
  EXPECT_GE(order, 1.8);
  EXPECT_LT(err.back(), 1e-3);
}

// Tangent basis from a single face per vertex (classic normal mapping): the
// baseline of the paper's Fig. 4.
std::vector<Frame> singleFaceFrames(const Shell& s) {
  std::vector<Frame> out(s.vertexCount());
  for (std::uint32_t v = 0; v < s.vertexCount(); ++v) {
    const Face& f = s.mesh.faces[*s.adjacency.facesBegin(v)];  // the first incident face
    glm::dvec2 a(s.mesh.flat[f[0]]), b(s.mesh.flat[f[1]]), c(s.mesh.flat[f[2]]);
    glm::dvec2 u = b - a, w = c - a;
    double det = u.x * w.y - u.y * w.x;
    glm::dvec3 eu = s.mesh.curved[f[1]] - s.mesh.curved[f[0]],
               ew = s.mesh.curved[f[2]] - s.mesh.curved[f[0]];
    glm::dvec3 jx = eu * (w.y / det) + ew * (-u.y / det);
    Frame fr;
    fr.n = s.normals[v];
    fr.x = glm::normalize(jx - glm::dot(jx, fr.n) * fr.n);
    fr.y = glm::cross(fr.n, fr.x);
    out[v] = fr;
  }
  return out;
}

TEST(Frames, Figure4TriangulationIndependence) {
  // Two triangulations of the same vertices of a sheared, bent surface.
  auto map = [](double u, double v) {
    return glm::dvec3(u + 0.35 * v * v, v + 0.25 * u * v, 0.4 * std::sin(1.3 * u) + 0.2 * v * v);
  };
  Shell a = Shell::build(gridPair(10, 10, 2.0, 2.0, map, Diagonal::Forward), 1, 1);
  Shell b = Shell::build(gridPair(10, 10, 2.0, 2.0, map, Diagonal::Backward), 1, 1);
  std::vector<Frame> sa = singleFaceFrames(a), sb = singleFaceFrames(b);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  double frameSum = 0, singleSum = 0, frameMax = 0, singleMax = 0;
  int count = 0;
  for (std::uint32_t v = 0; v < a.vertexCount(); ++v) {
    for (int k = 0; k < 8; ++k) {
      glm::dvec3 rbar = glm::normalize(glm::dvec3(uni(rng), uni(rng), -1.0));
      double ef = angleBetween(transformRay(a.frames[v], rbar), transformRay(b.frames[v], rbar));
      double es = angleBetween(transformRay(sa[v], rbar), transformRay(sb[v], rbar));
      frameSum += ef;
      singleSum += es;
      frameMax = std::max(frameMax, ef);
      singleMax = std::max(singleMax, es);
      ++count;
    }
  }
  double frameMean = frameSum / count, singleMean = singleSum / count;
  std::printf("fig4: frame-based mean %.3e max %.3e rad; single-face mean %.3e max %.3e rad\n",
              frameMean, frameMax, singleMean, singleMax);
  RecordProperty("frame_mean_rad", std::to_string(frameMean));
  RecordProperty("single_face_mean_rad", std::to_string(singleMean));
  EXPECT_LT(frameMean, 0.5 * singleMean);
  EXPECT_LT(frameMax, singleMax);
}

}  // namespace
}  // namespace thinvol
