// ROI selection (paper Sect. 5.2): Camera::project as pixelRay's inverse,
// rectangles against analytic oracles, the crop box, and expansion by
// distance against brute force.
#include "interaction/Selection.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "InteractionTestUtil.hpp"

namespace thinvol::interaction {
namespace {

// A shell holding only positions (selection reads no frames).
Shell pointShell(std::vector<glm::dvec3> flat, std::vector<glm::dvec3> curved) {
  Shell s;
  s.mesh.flat = std::move(flat);
  s.mesh.curved = std::move(curved);
  return s;
}

Camera randomCamera(std::mt19937& rng, Camera::Kind kind) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Camera c;
  c.kind = kind;
  c.width = 64 + int(100 * (u(rng) + 1));
  c.height = 48 + int(100 * (u(rng) + 1));
  c.eye = glm::dvec3(u(rng), u(rng), 3.0 + u(rng));
  c.target = glm::dvec3(0.3 * u(rng), 0.3 * u(rng), 0.2 * u(rng));
  c.up = glm::normalize(glm::dvec3(0.2 * u(rng), 1.0, 0.2 * u(rng)));
  c.fovYDegrees = 30.0 + 20.0 * (u(rng) + 1);
  c.orthoWidth = 2.0 + u(rng);
  c.orthoHeight = 1.5 + u(rng);
  return c;
}

TEST(CameraProject, InvertsPixelRay) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> t(0.5, 10.0);
  for (Camera::Kind kind : {Camera::Kind::Perspective, Camera::Kind::Orthographic})
    for (int c = 0; c < 20; ++c) {
      Camera cam = randomCamera(rng, kind);
      std::uniform_int_distribution<int> pi(0, cam.width - 1), pj(0, cam.height - 1);
      for (int k = 0; k < 50; ++k) {
        int i = pi(rng), j = pj(rng);
        Ray r = cam.pixelRay(i, j);
        glm::dvec2 px = cam.project(r.origin + t(rng) * r.direction);
        EXPECT_NEAR(px.x, i + 0.5, 1e-9);
        EXPECT_NEAR(px.y, j + 0.5, 1e-9);
      }
    }
}

TEST(CameraProject, BehindAPerspectiveCameraHasNoImage) {
  Camera cam;  // eye (0,0,1) looking at the origin
  EXPECT_TRUE(std::isnan(cam.project({0, 0, 2}).x));
  EXPECT_TRUE(std::isnan(cam.project({0.3, 0, 1}).y));  // in the eye plane
  glm::dvec2 c = cam.project({0, 0, 0});
  EXPECT_NEAR(c.x, cam.width / 2.0, 1e-12);
  EXPECT_NEAR(c.y, cam.height / 2.0, 1e-12);
  Shell s = pointShell({{0, 0, 2}, {0, 0, 0}}, {{0, 0, 2}, {0, 0, 0}});
  SelectionMask m = selectInRect(s, cam, {0, 0, double(cam.width), double(cam.height)});
  EXPECT_EQ(m, (SelectionMask{0, 1}));
}

TEST(Selection, RectangleOnTheFittedFlatView) {
  // Spec §3 --fit: pixel centre (i, j) <-> x = x0 + (i+1/2) w/W,
  // y = y1 - (j+1/2) h/H, so a vertex's pixel coordinate is
  // ((x - x0) W/w, (y1 - y) H/h): the oracle, independent of project().
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Shell s = test::bumpyShell(40, 30, 4.0, 3.0);
  glm::dvec3 lo, hi;
  s.flatBounds(lo, hi);
  Camera cam = Camera::fit(lo, hi, 400, Camera::fitHeight(lo, hi, 400));
  const double w = hi.x - lo.x, h = hi.y - lo.y;
  for (int c = 0; c < 30; ++c) {
    ScreenRect r{400 * u(rng), cam.height * u(rng), 400 * u(rng), cam.height * u(rng)};
    SelectionMask m = selectInRect(s, cam, r);
    ASSERT_EQ(m.size(), s.vertexCount());
    for (std::size_t v = 0; v < s.vertexCount(); ++v) {
      double px = (s.mesh.flat[v].x - lo.x) * cam.width / w;
      double py = (hi.y - s.mesh.flat[v].y) * cam.height / h;
      double dx = std::min(std::abs(px - r.x0), std::abs(px - r.x1));
      double dy = std::min(std::abs(py - r.y0), std::abs(py - r.y1));
      if (dx < 1e-9 || dy < 1e-9) continue;  // on an edge up to rounding
      bool want = px >= std::min(r.x0, r.x1) && px <= std::max(r.x0, r.x1) &&
                  py >= std::min(r.y0, r.y1) && py <= std::max(r.y0, r.y1);
      EXPECT_EQ(m[v] != 0, want) << "rect " << c << " vertex " << v;
    }
  }
}

TEST(Selection, RectangleInAPerspectiveView) {
  // Vertices placed where pixel centres' rays meet z = 0 project onto those
  // pixel centres, so the rectangle [i0, i1] x [j0, j1] (in pixel centres)
  // selects exactly the vertices of those pixels.
  std::mt19937 rng(5);
  Camera cam = randomCamera(rng, Camera::Kind::Perspective);
  cam.eye = glm::dvec3(0.4, -0.3, 2.5);
  std::vector<glm::dvec3> pts;
  std::vector<glm::ivec2> pix;
  for (int j = 0; j < cam.height; j += 7)
    for (int i = 0; i < cam.width; i += 5) {
      Ray r = cam.pixelRay(i, j);
      if (!(r.direction.z < -1e-3)) continue;
      pts.push_back(r.origin - (r.origin.z / r.direction.z) * r.direction);
      pix.emplace_back(i, j);
    }
  ASSERT_GT(pts.size(), 100u);
  Shell s = pointShell(pts, pts);
  ScreenRect rect{30.0, 20.0, 12.0, 60.0};
  SelectionMask m = selectInRect(s, cam, rect);
  int selected = 0;
  for (std::size_t v = 0; v < pts.size(); ++v) {
    bool want = pix[v].x + 0.5 >= 12.0 && pix[v].x + 0.5 <= 30.0 && pix[v].y + 0.5 >= 20.0 &&
                pix[v].y + 0.5 <= 60.0;
    EXPECT_EQ(m[v] != 0, want) << v;
    selected += want;
  }
  EXPECT_GT(selected, 3);
}

TEST(Selection, BoxOfTheSelectedCurvedVertices) {
  Shell s = pointShell({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{5, 1, 2}, {-1, 3, 0}, {9, 9, 9}});
  EXPECT_FALSE(selectionBox(s, {0, 0, 0}).has_value());
  auto box = selectionBox(s, {1, 1, 0});
  ASSERT_TRUE(box.has_value());
  EXPECT_EQ(box->lo, glm::dvec3(-1, 1, 0));
  EXPECT_EQ(box->hi, glm::dvec3(5, 3, 2));
}

TEST(Selection, ExpandEqualsBruteForce) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Two parallel "windings" 1 apart plus scattered points: the case the
  // expansion is for (paper Sect. 5.2), and the general one.
  std::vector<glm::dvec3> pts;
  for (int k = 0; k < 1500; ++k) pts.emplace_back(5 * u(rng), 5 * u(rng), k % 2 ? 0.0 : 1.0);
  for (int k = 0; k < 1500; ++k)
    pts.emplace_back(8 * u(rng) - 1.5, 8 * u(rng) - 1.5, 4 * u(rng) - 2);
  Shell s = pointShell(pts, pts);
  for (int c = 0; c < 20; ++c) {
    SelectionMask mask(pts.size(), 0);
    double fraction = c % 4 == 0 ? 0.002 : 0.05;
    for (auto& m : mask) m = u(rng) < fraction;
    double dMin = c % 5 == 0 ? 0.0 : 0.8 * u(rng), dMax = dMin + 0.5 * u(rng);
    SelectionMask got = expandSelection(s, mask, dMin, dMax);
    int added = 0;
    for (std::size_t v = 0; v < pts.size(); ++v) {
      bool want = mask[v] != 0;
      if (!want) {
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t q = 0; q < pts.size(); ++q)
          if (mask[q]) best = std::min(best, squaredDistance(pts[v], pts[q]));
        want = best >= dMin * dMin && best <= dMax * dMax;
        added += want;
      }
      ASSERT_EQ(got[v] != 0, want) << "case " << c << " vertex " << v;
    }
    if (c % 4 != 0) {
      EXPECT_GT(added, 0) << c;
    }
  }
  SelectionMask some(pts.size(), 0);
  some[3] = 1;
  EXPECT_EQ(expandSelection(s, some, 1.0, 0.5), some);  // dMin > dMax
  EXPECT_EQ(expandSelection(s, SelectionMask(pts.size(), 0), 0.0, 10.0),
            SelectionMask(pts.size(), 0));
}

}  // namespace
}  // namespace thinvol::interaction
