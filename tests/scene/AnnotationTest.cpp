// --annotate: the picture's edges are labelled with the LPS directions the
// screen's right and up take on M_curv at the centre (through the frame
// C_p), the scale bar is a round length of about a fifth of the width, and
// drawing touches only the labels and the bar.
#include <gtest/gtest.h>

#include <cmath>

#include "TestMeshes.hpp"
#include "scene/Annotation.hpp"
#include "scene/Shell.hpp"

namespace thinvol {
namespace {

TEST(Annotation, LabelsNameTheDominantAxes) {
  EXPECT_EQ(orientationLabel({1, 0, 0}), "L");
  EXPECT_EQ(orientationLabel({-1, 0, 0}), "R");
  EXPECT_EQ(orientationLabel({0, 1, 0}), "P");
  EXPECT_EQ(orientationLabel({0, -1, 0}), "A");
  EXPECT_EQ(orientationLabel({0, 0, 1}), "S");
  EXPECT_EQ(orientationLabel({0.2, 0.1, -1}), "I");
  EXPECT_EQ(orientationLabel({0.9, -0.6, 0.1}), "LA");
  EXPECT_EQ(orientationLabel({0, 0, 0}), "");
}

// A 40 x 20 mm sheet whose M_curv is M_flat turned by `turn` about z and
// stood up (its v along +z): the labels follow M_curv, not the screen.
Shell sheet(double turn, bool standing) {
  MeshPair m = test::gridPair(20, 10, 40.0, 20.0, [&](double u, double v) {
    const glm::dvec3 p = standing ? glm::dvec3(u, 0.0, v) : glm::dvec3(u, v, 0.0);
    return glm::dvec3(std::cos(turn) * p.x - std::sin(turn) * p.y,
                      std::sin(turn) * p.x + std::cos(turn) * p.y, p.z);
  });
  return Shell::build(m, 1.0, 1.0);
}

TEST(Annotation, EdgesFollowMCurvsFrameAndTheBarIsRound) {
  struct Case {
    double turn;
    bool standing;
    const char *right, *up;
  };
  const double q = 0.5 * 3.14159265358979323846;
  for (const Case& c : {Case{0.0, false, "L", "P"}, Case{q, false, "P", "R"},
                        Case{2 * q, false, "R", "A"}, Case{0.0, true, "L", "S"}}) {
    const Shell s = sheet(c.turn, c.standing);
    glm::dvec3 lo, hi;
    s.flatBounds(lo, hi);
    const Camera cam = Camera::fit(lo, hi, 200, 100);
    const ViewAnnotation a = annotateThinView(s, cam);
    ASSERT_TRUE(a.valid);
    EXPECT_EQ(a.right, c.right) << c.turn;
    EXPECT_EQ(a.up, c.up) << c.turn;
    EXPECT_EQ(a.left, orientationLabel(-glm::dvec3(c.right[0] == 'L' ? 1 : c.right[0] == 'R' ? -1 : 0,
                                                   c.right[0] == 'P' ? 1 : 0, 0)));
    EXPECT_NEAR(a.mmPerPixel, 40.0 / 200.0, 1e-9);
    EXPECT_EQ(a.barMm, 5.0) << "a fifth of 40 mm, rounded down to 1, 2 or 5 x 10^k";
    EXPECT_EQ(a.barPixels, 25);
  }
  // Off M_flat at the centre: nothing to say.
  const Shell s = sheet(0.0, false);
  Camera away = Camera::fit(glm::dvec3(100, 100, 0), glm::dvec3(140, 120, 0), 200, 100);
  EXPECT_FALSE(annotateThinView(s, away).valid);
}

TEST(Annotation, DrawingTouchesOnlyTheLabelsAndTheBar) {
  const Shell s = sheet(0.0, false);
  glm::dvec3 lo, hi;
  s.flatBounds(lo, hi);
  const Camera cam = Camera::fit(lo, hi, 200, 100);
  ImageRGBA img(200, 100);
  for (auto& p : img.pixels) p = glm::vec4(0.25f, 0.5f, 0.75f, 1.0f);
  const ImageRGBA before = img;
  drawAnnotation(img, annotateThinView(s, cam));
  std::size_t changed = 0, centre = 0;
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 200; ++x)
      if (img.at(x, y) != before.at(x, y)) {
        ++changed;
        centre += std::abs(x - 100) < 30 && std::abs(y - 50) < 20;
      }
  EXPECT_GT(changed, 100u) << "four labels and a bar";
  EXPECT_LT(changed, 2000u);
  EXPECT_EQ(centre, 0u) << "the middle of the picture stays clear";
}

}  // namespace
}  // namespace thinvol
