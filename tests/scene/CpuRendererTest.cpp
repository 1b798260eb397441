// The CPU reference renderer on analytic scenes: a slab under a plane, the
// segment rules of spec §2 (zero length, clipping), precision at huge
// coordinates, step independence of opacity correction, the classical view.
#include <gtest/gtest.h>

#include <cmath>

#include "TestMeshes.hpp"
#include "scene/CpuRenderer.hpp"

namespace thinvol {
namespace {

// 32^3 uint8 volume, spacing 0.5 mm: value 200 where z index is in [12, 20].
Volume slabVolume(glm::dvec3 origin = glm::dvec3(0.0)) {
  Volume v({32, 32, 32}, VoxelType::U8);
  v.setSpacing({0.5, 0.5, 0.5});
  v.setOrigin(origin);
  for (int k = 12; k <= 20; ++k)
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i) v.setVoxel(i, j, k, 200);
  v.updateStatistics();
  return v;
}

// M_curv: the plane z = 8 mm (index 16) over the volume; M_flat the same in z = 0.
Shell planeShell(double front, double back, glm::dvec3 offset = glm::dvec3(0.0),
                 double size = 15.5) {
  MeshPair m = test::gridPair(8, 8, size, size,
                              [&](double u, double v) { return glm::dvec3(u, v, 8.0) + offset; });
  for (auto& p : m.flat) p += glm::dvec3(offset.x, offset.y, 0.0);
  return Shell::build(m, front, back);
}

Camera fitCamera(const Shell& s, int w) {
  glm::dvec3 lo, hi;
  s.flatBounds(lo, hi);
  return Camera::fit(lo, hi, w, Camera::fitHeight(lo, hi, w));
}

TEST(CpuRenderer, FitCameraPixelMapping) {
  Camera c = Camera::fit({10, 20, 0}, {30, 30, 0}, 40, 20);
  Ray r = c.pixelRay(0, 0);
  double t = -r.origin.z / r.direction.z;
  glm::dvec3 p = r.origin + t * r.direction;
  EXPECT_NEAR(p.x, 10 + 0.5 * 20.0 / 40, 1e-12);
  EXPECT_NEAR(p.y, 30 - 0.5 * 10.0 / 20, 1e-12);
  EXPECT_NEAR(glm::length(r.direction - glm::dvec3(0, 0, -1)), 0.0, 1e-15);
  EXPECT_EQ(Camera::fitHeight({0, 0, 0}, {900, 130, 0}, 450), 65);
}

TEST(CpuRenderer, MipOfSlabIsTheSlabValue) {
  Volume v = slabVolume();
  Shell s = planeShell(1.0, 1.0);
  RenderParams p;
  p.mode = RenderMode::Mip;
  p.tfMin = 0;
  p.tfMax = 255;
  CpuRenderStats st;
  ImageRGBA img = renderThinCpu(v, s, fitCamera(s, 31), p, {}, &st);
  EXPECT_EQ(st.raysHit, std::uint64_t(img.width) * img.height);
  EXPECT_EQ(st.nonFinite, 0u);
  for (const auto& px : img.pixels) EXPECT_NEAR(px.r, 200.0 / 255.0, 1e-6);
}

TEST(CpuRenderer, DvrMatchesAnalyticCompositing) {
  // Constant value inside the segment: opacity per voxel length a0 = 200/255
  // over a path of L mm composites to 1 - (1 - a0)^(L / spacing).
  Volume v = slabVolume();
  for (double L : {0.5, 1.0, 1.5}) {
    Shell s = planeShell(L / 2, L / 2);
    RenderParams p;
    p.tfMin = 0;
    p.tfMax = 255;
    p.stepVoxels = 0.25;
    p.earlyTerminationAlpha = 2.0;  // off
    ImageRGBA img = renderThinCpu(v, s, fitCamera(s, 16), p);
    double a0 = 200.0 / 255.0, expected = 1.0 - std::pow(1.0 - a0, L / 0.5);
    for (const auto& px : img.pixels) {
      EXPECT_NEAR(px.a, expected, 1e-6) << "L " << L;
      EXPECT_NEAR(px.r, expected * a0, 1e-6) << "L " << L;
    }
  }
}

TEST(CpuRenderer, IsoDistanceColoursBySide) {
  // Iso surface at the slab's top face (z index ~11.5 -> 5.75 mm, 2.25 mm
  // before M_curv seen from +z): hits are red, not blue.
  Volume v = slabVolume();
  Shell s = planeShell(3.0, 3.0);
  RenderParams p;
  p.mode = RenderMode::IsoDistance;
  p.iso = 100;
  ImageRGBA img = renderThinCpu(v, s, fitCamera(s, 16), p);
  for (const auto& px : img.pixels) {
    EXPECT_NEAR(px.a, 1.0, 1e-12);
    EXPECT_GT(px.r, px.b + 0.3);
  }
  // Seen from -z the same surface lies behind M_curv on the other side: the
  // bottom face (index 20.5 = 10.25 mm) is 2.25 mm before it -> also red.
  Camera back = fitCamera(s, 16);
  back.eye.z = -back.eye.z;
  ImageRGBA img2 = renderThinCpu(v, s, back, p);
  for (const auto& px : img2.pixels) EXPECT_GT(px.r, px.b + 0.3);
}

TEST(CpuRenderer, ZeroLengthSegmentsAreSkipped) {
  Volume v = slabVolume();
  Shell s = planeShell(0.0, 0.0);
  CpuRenderStats st;
  ImageRGBA img = renderThinCpu(v, s, fitCamera(s, 16), RenderParams{}, {}, &st);
  EXPECT_EQ(st.samples, 0u);
  for (const auto& px : img.pixels) EXPECT_EQ(px.a, 0.0f);
}

TEST(CpuRenderer, SegmentsLeavingTheVolumeAreClipped) {
  // A plane twice the volume's width: outside pixels are transparent, inside
  // ones unchanged, nothing non-finite.
  Volume v = slabVolume();
  Shell s = planeShell(1.0, 1.0, glm::dvec3(-7.75, -7.75, 0.0), 31.0);
  RenderParams p;
  p.mode = RenderMode::Mip;
  CpuRenderStats st;
  ImageRGBA img = renderThinCpu(v, s, fitCamera(s, 32), p, {}, &st);
  EXPECT_EQ(st.nonFinite, 0u);
  EXPECT_EQ(img.at(1, 1).a, 0.0f);
  EXPECT_NEAR(img.at(16, 16).r, 200.0 / 255.0, 1e-6);
}

TEST(CpuRenderer, HugeCoordinatesRenderTheSame) {
  glm::dvec3 offset(1e6, -1e6, 5e5);
  Volume v0 = slabVolume(), v1 = slabVolume(offset);
  Shell s0 = planeShell(2.0, 2.0), s1 = planeShell(2.0, 2.0, offset);
  RenderParams p;
  p.mode = RenderMode::Iso;
  p.iso = 100;
  ImageRGBA a = renderThinCpu(v0, s0, fitCamera(s0, 24), p);
  ImageRGBA b = renderThinCpu(v1, s1, fitCamera(s1, 24), p);
  ImageDiff d = compareImages(a, b);
  EXPECT_LT(d.maxAbs, 1e-3);
}

TEST(CpuRenderer, OpacityCorrectionMakesStepIrrelevant) {
  // A smooth field: the ramp of a Gaussian blob.
  Volume v({32, 32, 32}, VoxelType::F32);
  for (int k = 0; k < 32; ++k)
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i) {
        double r2 = (i - 15.5) * (i - 15.5) + (j - 15.5) * (j - 15.5) + (k - 16) * (k - 16);
        v.setVoxel(i, j, k, 255.0 * std::exp(-r2 / 60.0));
      }
  v.updateStatistics();
  Shell s = Shell::build(
      test::gridPair(8, 8, 31.0, 31.0, [](double x, double y) { return glm::dvec3(x, y, 16.0); }),
      8.0, 8.0);
  RenderParams p;
  p.tfMin = 20;
  p.tfMax = 255;
  p.opacityScale = 0.3;
  p.stepVoxels = 1.0;
  ImageRGBA coarse = renderThinCpu(v, s, fitCamera(s, 32), p);
  p.stepVoxels = 0.125;
  ImageRGBA fine = renderThinCpu(v, s, fitCamera(s, 32), p);
  EXPECT_LT(compareImages(coarse, fine).rmse, 1.0);  // 8-bit units
}

TEST(CpuRenderer, ClassicalViewWithSurfaceAndCrop) {
  Volume v = slabVolume();
  Shell s = planeShell(1.0, 1.0);
  Camera c;
  c.width = c.height = 24;
  c.eye = {7.75, 7.75, 40};
  c.target = {7.75, 7.75, 8};
  c.up = {0, 1, 0};
  c.fovYDegrees = 30;
  RenderParams p;
  p.mode = RenderMode::Iso;
  p.iso = 100;
  CpuRenderStats st;
  ImageRGBA withSurface = renderClassicalCpu(v, &s, c, p, {}, &st);
  // The slab's top (iso) is hit before the plane inside it: white, not gold.
  EXPECT_NEAR(withSurface.at(12, 12).r, withSurface.at(12, 12).b, 1e-9);
  EXPECT_GT(withSurface.at(12, 12).a, 0.99f);
  // Crop to the inside of the slab: the plane (gold: r > b) is now first.
  p.crop = Box{{0, 0, 7.0}, {15.5, 15.5, 15.5}};
  p.mode = RenderMode::Mip;
  p.tfMin = 250;  // the slab itself invisible
  ImageRGBA cropped = renderClassicalCpu(v, &s, c, p);
  EXPECT_GT(cropped.at(12, 12).r, cropped.at(12, 12).b + 0.2);
  EXPECT_NEAR(cropped.at(12, 12).a, 1.0, 1e-6);
}

}  // namespace
}  // namespace thinvol

namespace thinvol {
namespace {

TEST(CpuRenderer, VertexOverlayIsCompositedOverTheThinView) {
  Volume v = slabVolume();
  Shell s = planeShell(1.0, 1.0);
  RenderParams p;
  p.mode = RenderMode::Mip;
  ImageRGBA plain = renderThinCpu(v, s, fitCamera(s, 16), p);
  // Half-opaque red everywhere: out = overlay + (1 - 0.5) * plain.
  s.overlay.assign(s.vertexCount(), glm::vec4(0.5f, 0.0f, 0.0f, 0.5f));
  ImageRGBA over = renderThinCpu(v, s, fitCamera(s, 16), p);
  for (std::size_t i = 0; i < over.pixels.size(); ++i) {
    EXPECT_NEAR(over.pixels[i].r, 0.5 + 0.5 * plain.pixels[i].r, 1e-6);
    EXPECT_NEAR(over.pixels[i].g, 0.5 * plain.pixels[i].g, 1e-6);
    EXPECT_NEAR(over.pixels[i].a, 0.5 + 0.5 * plain.pixels[i].a, 1e-6);
  }
}

}  // namespace
}  // namespace thinvol
