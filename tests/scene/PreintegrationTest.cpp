// The pre-integration table (scene/Preintegration.hpp): a step of constant
// value equals one post-classified step, the step correction, the rule for
// steps below the window, a narrow window on uint16 values, steps through
// the window's ends, non-finite ends; on smooth fields with a sharp window, dvr
// pre-integrated at a coarse step is closer to the fine-step (1/16 voxel)
// reference than post-classification at the same step (on the phantoms'
// 1-2 voxel sheets it is not: docs/accuracy.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "TestPhantoms.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/Preintegration.hpp"
#include "scene/Shell.hpp"

namespace thinvol {
namespace {

RenderParams ramp(double opacityScale) {
  RenderParams p;
  p.tfMin = 40.0;
  p.tfMax = 200.0;
  p.opacityScale = opacityScale;
  return p;
}

TEST(PreintegrationTable, ConstantValueEqualsOnePostClassifiedStep) {
  const RenderParams p = ramp(0.7);
  const double h = 1.5, spacing = 0.75;
  PreintegrationTable t = PreintegrationTable::build(p, h, spacing, 256);
  // The table spans the window [40, 200] in 255 intervals: at its ends
  // and outside it exact, between its entries bilinear (far below 1/255).
  for (int v : {0, 40, 41, 100, 199, 200, 255}) {
    const double s = tfRamp(v, p.tfMin, p.tfMax);
    const double alpha0 = std::min(1.0, s * p.opacityScale);
    const double tol = v <= 40 || v >= 200 ? 1e-12 : 1e-5;
    for (double dt : {h, 0.4 * h}) {
      const double alpha = 1.0 - std::pow(1.0 - alpha0, dt / spacing);
      glm::dvec4 e = t.lookup(v, v, dt);
      EXPECT_NEAR(e.a, alpha, tol) << v << " dt " << dt;
      EXPECT_NEAR(e.r, s * alpha, tol) << v << " dt " << dt;
      EXPECT_EQ(e.r, e.b);
    }
  }
}

TEST(PreintegrationTable, StepsBelowTheWindowAreTransparentAndRisingStepsAreNot) {
  PreintegrationTable t = PreintegrationTable::build(ramp(1.0), 1.0, 1.0, 256);
  EXPECT_EQ(t.lookup(39.5, 40.0, 1.0), glm::dvec4(0.0));
  EXPECT_EQ(t.lookup(0.0, 12.3, 0.5), glm::dvec4(0.0));
  // A step rising through the window: between its two end values' own steps.
  glm::dvec4 lo = t.lookup(60.0, 60.0, 1.0), hi = t.lookup(180.0, 180.0, 1.0);
  glm::dvec4 rising = t.lookup(60.0, 180.0, 1.0), falling = t.lookup(180.0, 60.0, 1.0);
  EXPECT_GT(rising.a, lo.a);
  EXPECT_LT(rising.a, hi.a);
  EXPECT_NEAR(rising.a, falling.a, 1e-12);  // opacity does not depend on the order...
  EXPECT_LT(rising.r, falling.r);           // ...colour does: the bright end in front wins
  EXPECT_EQ(PreintegrationTable::build(ramp(0.0), 1.0, 1.0, 16).lookup(200, 255, 1.0),
            glm::dvec4(0.0));
}

// The fine reference of one step: post-classified sub-steps (10 000).
glm::dvec4 fineStep(const RenderParams& p, double front, double back, double dt, double spacing) {
  constexpr int kFine = 10000;
  glm::dvec3 c(0.0);
  double a = 0.0;
  for (int j = 0; j < kFine; ++j) {
    const double v = front + (j + 0.5) / kFine * (back - front);
    const double s = tfRamp(v, p.tfMin, p.tfMax);
    const double alpha0 = std::min(1.0, s * p.opacityScale);
    if (alpha0 <= 0.0) continue;
    const double alpha = 1.0 - std::pow(1.0 - alpha0, dt / kFine / spacing);
    c += (1.0 - a) * alpha * glm::dvec3(s);
    a += (1.0 - a) * alpha;
  }
  return glm::dvec4(c, a);
}

// uint16 data, a 400-wide window: the table spans the window, so a constant
// value inside it is one post-classified step (a table over the data's
// 0..65535 put the window into ~1.5 of its 256 bins: 0.0054 against 0.0010
// at 30025), and steps that enter, cross or leave the window match the fine
// reference.
TEST(PreintegrationTable, ANarrowWindowOnUint16DataIsResolved) {
  RenderParams p;
  p.tfMin = 29825.0;
  p.tfMax = 30225.0;
  p.opacityScale = 0.05;
  const double h = 1.0, spacing = 1.0;
  PreintegrationTable t = PreintegrationTable::build(p, h, spacing, 256);
  for (double v : {29825.0, 29900.0, 30025.0, 30224.0, 30225.0, 40000.0}) {
    const double s = tfRamp(v, p.tfMin, p.tfMax);
    const double alpha = 1.0 - std::pow(1.0 - std::min(1.0, s * p.opacityScale), h / spacing);
    const glm::dvec4 e = t.lookup(v, v, h);
    EXPECT_NEAR(e.a, alpha, 1e-6 + 1e-3 * alpha) << v;
    EXPECT_NEAR(e.r, s * alpha, 1e-6 + 1e-3 * s * alpha) << v;
  }
  struct Step {
    double front, back;
  };
  for (Step st : {Step{0.0, 30025.0}, Step{30025.0, 0.0}, Step{29000.0, 31000.0},
                  Step{31000.0, 29000.0}, Step{30100.0, 65535.0}, Step{65535.0, 0.0},
                  Step{40000.0, 50000.0}, Step{29900.0, 30200.0}}) {
    for (double dt : {1.0, 0.37}) {
      const glm::dvec4 e = t.lookup(st.front, st.back, dt);
      const glm::dvec4 ref = fineStep(p, st.front, st.back, dt, spacing);
      for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(e[c], ref[c], 2e-4 + 2e-3 * ref[c])
            << st.front << " -> " << st.back << " dt " << dt << " channel " << c;
    }
  }
}

// Missing (non-finite) ends make the step transparent.
TEST(PreintegrationTable, NonFiniteEndsAreTransparent) {
  PreintegrationTable t = PreintegrationTable::build(ramp(1.0), 1.0, 1.0, 64);
  const double nan = std::nan(""), inf = HUGE_VAL;
  for (auto [f, b] : {std::pair{nan, 100.0}, std::pair{100.0, nan}, std::pair{inf, 100.0},
                      std::pair{-inf, 250.0}, std::pair{nan, nan}})
    EXPECT_EQ(t.lookup(f, b, 1.0), glm::dvec4(0.0)) << f << " -> " << b;
}

double rmse(const ImageRGBA& a, const ImageRGBA& b) {
  return compareImages(a, b).rmse;
}

// Along a linear field the slab between two samples is exactly what the
// table integrates: a coarse step matches the fine reference where
// post-classification does not.
TEST(PreintegrationAccuracy, LinearFieldAtACoarseStepMatchesTheFineReference) {
  Volume v(glm::ivec3(24, 24, 64), VoxelType::F32);
  for (int k = 0; k < 64; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 24; ++i) v.setVoxel(i, j, k, 4.0 * k);
  v.updateStatistics();
  Camera cam = test::classicalTestCamera(v);
  RenderParams p;
  p.tfMin = 118.0;  // a window one voxel wide along z: post-classification at
  p.tfMax = 122.0;  // 4 voxels samples it once or not at all
  p.opacityScale = 0.5;
  p.stepVoxels = 1.0 / 16.0;
  const ImageRGBA reference = renderClassicalCpu(v, nullptr, cam, p, {});
  p.stepVoxels = 4.0;
  const ImageRGBA post = renderClassicalCpu(v, nullptr, cam, p, {});
  p.preintegrated = true;
  const ImageRGBA pre = renderClassicalCpu(v, nullptr, cam, p, {});
  const double ePost = rmse(post, reference), ePre = rmse(pre, reference);
  std::printf("  linear field, step 4 vs 1/16: post-classified rmse %.3f, pre-integrated %.3f\n",
              ePost, ePre);
  EXPECT_LT(ePre, 0.25 * ePost);
}

// A smooth spherical shell (Gaussian profile, sigma 3 voxels) seen through
// a narrow window: the transfer function, not the data, has the high
// frequencies, the case pre-integration is for. At a step of 2 voxels it is
// closer to the 1/16-voxel reference than post-classification (classical view).
TEST(PreintegrationAccuracy, SmoothShellAtACoarseStepIsCloserThanPostClassification) {
  const int n = 48;
  Volume v(glm::ivec3(n), VoxelType::U8);
  const glm::dvec3 c(0.5 * (n - 1));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double d = (glm::length(glm::dvec3(i, j, k) - c) - 16.0) / 3.0;
        v.setVoxel(i, j, k, 250.0 * std::exp(-d * d));
      }
  v.updateStatistics();
  const Camera cam = test::classicalTestCamera(v);
  RenderParams p;
  p.tfMin = 170.0;
  p.tfMax = 190.0;
  p.opacityScale = 0.3;
  for (double step : {2.0, 1.0}) {
    p.preintegrated = false;
    p.stepVoxels = 1.0 / 16.0;
    const ImageRGBA reference = renderClassicalCpu(v, nullptr, cam, p, {});
    p.stepVoxels = step;
    const ImageRGBA post = renderClassicalCpu(v, nullptr, cam, p, {});
    p.preintegrated = true;
    const ImageRGBA pre = renderClassicalCpu(v, nullptr, cam, p, {});
    const double ePost = rmse(post, reference), ePre = rmse(pre, reference);
    std::printf("  smooth shell, step %g vs 1/16: post-classified rmse %.3f, pre-integrated %.3f\n",
                step, ePost, ePre);
    EXPECT_LT(ePre, 0.5 * ePost) << "step " << step;
  }
}

}  // namespace
}  // namespace thinvol
