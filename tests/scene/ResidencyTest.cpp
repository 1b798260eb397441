// The residency sets against what the renderer reads: the thin view rendered
// with every voxel outside the set replaced by garbage is bit-identical (and
// a shrunk set is not), an exact analytic oracle on a brick-per-voxel grid,
// Monte Carlo reads of random segments (offsets, constant thickness, painted
// lengths, anisotropic and rotated or sheared grids) inside the set.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "ResidencyTestUtil.hpp"

namespace thinvol {
namespace {

using namespace residency_test;

TEST(Residency, PhantomRendersIdenticalWithGarbageOutsideTheSet) {
  for (const char* name : {"scroll", "papyrus", "dome"}) {
    const Phantom& ph = cachedPhantom(name);
    const Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
    RenderComparer cmp(ph.volume, shell, viewCameras(shell, 5, 17), &ph.meta);
    const auto same = cmp.run(kAllModes, 8, 255.0, 0.0);
    EXPECT_EQ(same.differing, 0) << name << ": " << same.differing << " of " << same.images;
    EXPECT_GT(same.raysHit, std::uint64_t(same.images) * 300) << name;
    // The test can fail: with one brick per voxel, the set one voxel thinner
    // (the radius less one voxel) reads garbage in some image.
    const auto shrunk = cmp.run({{RenderMode::Dvr, true}, {RenderMode::Iso}, {RenderMode::Mip}}, 1,
                                255.0, -ph.volume.minSpacing(), false, true);
    EXPECT_GT(shrunk.differing, 0) << name << ": a shrunk set went unnoticed";
    std::printf(
        "[residency] %s: %d images identical, %llu fragments; one voxel thinner: image %d "
        "differs\n",
        name, same.images, static_cast<unsigned long long>(same.raysHit), shrunk.images);
  }
}

// A random volume under a plane, the iso value below nearly every voxel:
// iso hits at the segment's first sample, shaded by a gradient that reads
// half a voxel beyond the trilinear apron. Without the gradient's apron the
// shading changes; with it, nothing does.
TEST(Residency, GradientApronIsRead) {
  std::mt19937 rng(11);
  Volume v({20, 20, 20}, VoxelType::U8);
  std::uniform_int_distribution<int> val(40, 200);
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) v.setVoxel(i, j, k, val(rng));
  v.updateStatistics();
  MeshPair m = test::gridPair(4, 4, 15.0, 15.0,
                              [](double x, double y) { return dvec3(x + 2.1, y + 2.3, 9.3); });
  for (auto& p : m.flat) p += dvec3(2.1, 2.3, 0.0);
  const Shell shell = Shell::build(m, 2.2, 1.7);
  PhantomMeta meta;
  meta.iso = 20.0;
  RenderComparer cmp(v, shell, viewCameras(shell, 4, 5, 32, 32), &meta);
  const std::vector<ModeCase> iso = {{RenderMode::Iso}, {RenderMode::IsoDistance}};
  EXPECT_EQ(cmp.run(iso, 1, 255.0, 0.0).differing, 0);
  EXPECT_GT(cmp.run(iso, 1, 255.0, 0.0, /*dropGradients=*/true).differing, 0);
  // And the trilinear apron: dvr and mip read a voxel beyond the ball.
  const std::vector<ModeCase> other = {{RenderMode::Dvr, true}, {RenderMode::Mip}};
  EXPECT_EQ(cmp.run(other, 1, 255.0, 0.0).differing, 0);
  EXPECT_GT(cmp.run(other, 1, 255.0, -0.8).differing, 0);
}

// ---- geometry with an analytic oracle ----

// A rectangle z = z0, x ∈ [x0, x1], y ∈ [y0, y1] in a grid of anisotropic
// spacing with one brick per voxel: voxel i is resident exactly when the box
// of samples that read it, spacing * [i - a, i + a] ∩ the volume box, lies
// within R of the rectangle (a per-axis distance in this axis-aligned case).
TEST(Residency, ExactAgainstAnalyticDistanceOnAVoxelGrid) {
  const glm::ivec3 d(26, 22, 30);
  const dvec3 spacing(0.7, 1.3, 0.45);
  const dvec3 origin(-3.1, 2.2, 5.0);
  SourceLevel level;
  level.dims = d;
  level.spacing = spacing;
  level.origin = origin;
  const double x0 = origin.x + 4.37, x1 = origin.x + 12.9, y0 = origin.y + 3.11,
               y1 = origin.y + 21.7, z0 = origin.z + 6.173;
  MeshPair m = test::gridPair(3, 4, x1 - x0, y1 - y0,
                              [&](double u, double v) { return dvec3(x0 + u, y0 + v, z0); });
  for (double front : {0.0, 1.13, 2.61}) {
    const double back = 0.37 + 0.5 * front;
    const Shell shell = Shell::build(m, front, back);
    const double R = std::max(front, back);
    for (bool gradients : {false, true}) {
      ResidencyParams p;
      p.gradients = gradients;
      p.slackVoxels = 0.0;
      const BrickSet set = shellBricks(shell, p, level, 1);
      const double a = gradients ? 1.5 : 1.0;
      std::uint64_t expected = 0, mismatches = 0;
      for (int k = 0; k < d.z; ++k)
        for (int j = 0; j < d.y; ++j)
          for (int i = 0; i < d.x; ++i) {
            const dvec3 idx(i, j, k);
            const dvec3 lo = origin + spacing * glm::max(idx - a, dvec3(0.0));
            const dvec3 hi = origin + spacing * glm::min(idx + a, dvec3(d - 1));
            const double dx = std::max({0.0, lo.x - x1, x0 - hi.x});
            const double dy = std::max({0.0, lo.y - y1, y0 - hi.y});
            const double dz = std::max({0.0, lo.z - z0, z0 - hi.z});
            const bool in = dx * dx + dy * dy + dz * dz <= R * R;
            expected += in;
            mismatches += in != set.contains({i, j, k});
          }
      EXPECT_EQ(mismatches, 0u) << "front " << front << " gradients " << gradients;
      EXPECT_EQ(set.size(), expected);
    }
  }
}

// ---- Monte Carlo: every read voxel is in the set ----

// A wavy sheet through the middle of a grid with the given geometry, with
// per-vertex front/back painted (random, some zero).
TEST(Residency, AnisotropicRotatedAndShearedGrids) {
  std::mt19937 rng(5);
  for (int variant = 0; variant < 3; ++variant) {
    Volume v = randomVolume({34, 30, 26}, rng);
    v.setSpacing({0.6, 1.0, 0.35});
    v.setOrigin({12.5, -40.25, 3.0});
    glm::dmat3 D = variant == 0 ? glm::dmat3(1.0) : test::randomRotation(rng);
    if (variant == 2) D = D * glm::dmat3(dvec3(1, 0, 0), dvec3(0.35, 1, 0), dvec3(-0.2, 0.25, 1));
    v.setDirection(D);
    const Shell shell = wavySheet(v, rng, 2.2);
    for (bool gradients : {false, true})
      for (double kmax : {1.0, kMaxThicknessScale}) {
        ResidencyParams p;
        p.gradients = gradients;
        p.thicknessScaleMax = kmax;
        const BrickSet set = shellBricks(shell, p, sourceLevelOf(v), 4);
        MonteCarlo mc;
        mc.gradients = gradients;
        mc.thicknessScaleMax = kmax;
        const BrickSet reads = monteCarloReads(shell, v, 4, mc, 99u + std::uint32_t(variant));
        EXPECT_TRUE(set.includes(reads)) << "variant " << variant;
        std::printf(
            "[residency] grid %d, gradients %d, scale %.0f: %zu bricks of %llu, Monte Carlo %zu\n",
            variant, int(gradients), kmax, set.size(),
            static_cast<unsigned long long>(set.totalBricks()), reads.size());
        // With constant thickness the bound takes the face's plane for the
        // frame normals' plane (widened by their angle to it), looser on
        // this coarse, strongly curved sheet.
        EXPECT_LE(double(set.size()), (kmax == 1.0 ? 1.2 : 1.3) * double(reads.size()) + 8.0)
            << "variant " << variant;
      }
    // The renders: garbage outside the set never shows, and does one voxel in.
    RenderComparer cmp(v, shell, viewCameras(shell, 4, 41u + std::uint32_t(variant)), nullptr);
    const auto same = cmp.run(
        {{RenderMode::Dvr}, {RenderMode::Mip}, {RenderMode::Iso}, {RenderMode::Iso, false, true}},
        4, 255.0, 0.0);
    EXPECT_EQ(same.differing, 0) << "variant " << variant;
    EXPECT_GT(same.raysHit, 0u);
    EXPECT_GT(cmp.run({{RenderMode::Dvr}, {RenderMode::Iso}, {RenderMode::Mip}}, 1, 255.0,
                      -v.minSpacing(), false, true)
                  .differing,
              0)
        << "variant " << variant;
  }
}

// Front/back painted per vertex on a phantom: renders and Monte Carlo.
TEST(Residency, PaintedFrontAndBack) {
  const Phantom& ph = cachedPhantom("dome");
  Shell shell = Shell::build(ph.mesh, 0.0, 0.0);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (std::size_t i = 0; i < shell.vertexCount(); ++i) {
    const dvec3 x = shell.mesh.curved[i];
    // Smooth strokes plus noise, zero in places: front and back differ.
    shell.front[i] = std::max(0.0, 2.5 * std::sin(0.21 * x.x) * std::cos(0.17 * x.y)) *
                     (uni(rng) < 0.1 ? 0.0 : 1.0);
    shell.back[i] = 0.3 + 1.2 * uni(rng);
  }
  RenderComparer cmp(ph.volume, shell, viewCameras(shell, 4, 3), &ph.meta);
  EXPECT_EQ(cmp.run(kAllModes, 8, 255.0, 0.0).differing, 0);
  for (bool gradients : {false, true}) {
    ResidencyParams p;
    p.gradients = gradients;
    const BrickSet set = shellBricks(shell, p, sourceLevelOf(ph.volume), 8);
    MonteCarlo mc;
    mc.gradients = gradients;
    EXPECT_TRUE(set.includes(monteCarloReads(shell, ph.volume, 8, mc, 12)));
    // Painted lengths give a smaller set than their largest value everywhere.
    Shell uniform = shell;
    std::fill(uniform.front.begin(), uniform.front.end(), 2.5);
    std::fill(uniform.back.begin(), uniform.back.end(), 1.5);
    const BrickSet wide = shellBricks(uniform, p, sourceLevelOf(ph.volume), 8);
    EXPECT_TRUE(wide.includes(set));
    EXPECT_LT(set.size(), wide.size());
  }
}

// Offsets (spec §2: t ∈ [offset - front, offset + back]), which the CPU
// renderer does not take yet: Monte Carlo with the same rule.
TEST(Residency, OffsetsPerVertexAndBound) {
  const Phantom& ph = cachedPhantom("papyrus");
  Shell shell = Shell::build(ph.mesh, 0.6, 0.9);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<double> offsets(shell.vertexCount());
  for (double& o : offsets) o = 1.7 * uni(rng);
  for (double offsetMax : {0.0, 0.8}) {
    ResidencyParams p;
    p.offsets = offsets;
    p.offsetMax = offsetMax;
    const BrickSet set = shellBricks(shell, p, sourceLevelOf(ph.volume), 4);
    MonteCarlo mc;
    mc.offsets = &offsets;
    mc.offsetMax = offsetMax;
    const BrickSet reads = monteCarloReads(shell, ph.volume, 4, mc, 77);
    EXPECT_TRUE(set.includes(reads));
    ResidencyParams none;
    const BrickSet without = shellBricks(shell, none, sourceLevelOf(ph.volume), 4);
    EXPECT_TRUE(set.includes(without));
    EXPECT_GT(set.size(), without.size());
  }
}

// ---- tightness ----

}  // namespace
}  // namespace thinvol
