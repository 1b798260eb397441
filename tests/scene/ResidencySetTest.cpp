// The residency sets as sets: tightness against a brute-force estimate, the
// crop box, mapping between levels, huge grids, BrickSet itself, and the
// time of a 1M-vertex shell.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "ResidencyTestUtil.hpp"

namespace thinvol {
namespace {

using namespace residency_test;

TEST(Residency, ScrollSetIsTightAgainstBruteForce) {
  const Phantom& ph = cachedPhantom("scroll");
  const Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  const SourceLevel level = sourceLevelOf(ph.volume);
  for (int B : {4, 8, 16}) {
    ResidencyParams p;
    const BrickSet set = shellBricks(shell, p, level, B);
    MonteCarlo mc;
    mc.fragments = 60000;
    const BrickSet reads = monteCarloReads(shell, ph.volume, B, mc, 31);
    // The shell's bounding box, what a naive streamer would load.
    glm::dvec3 lo, hi;
    shell.curvedBounds(lo, hi);
    const double r = std::max(ph.meta.front, ph.meta.back);
    const BrickSet box = boxBricks({lo - r, hi + r}, p, level, B);
    const ResidencyStats st = set.stats(bytesPerVoxel(ph.volume.type()));
    std::printf(
        "[residency] scroll, bricks of %d: %llu of %llu bricks (%.2f %%, %.1f KiB), brute force "
        "%zu, shell bounding box %zu\n",
        B, static_cast<unsigned long long>(st.bricks),
        static_cast<unsigned long long>(st.totalBricks), 100.0 * st.fraction, st.bytes / 1024.0,
        reads.size(), box.size());
    EXPECT_TRUE(set.includes(reads));
    EXPECT_LE(double(set.size()), 1.08 * double(reads.size())) << "bricks of " << B;
    EXPECT_LT(set.size(), box.size()) << "bricks of " << B;
  }
}

// ---- the classical view's crop box ----

TEST(Residency, CropBoxBricks) {
  const Phantom& ph = cachedPhantom("papyrus");
  const SourceLevel level = sourceLevelOf(ph.volume);
  const dvec3 a = ph.volume.indexToPhysical(dvec3(20.3, 11.6, 7.2));
  const dvec3 b = ph.volume.indexToPhysical(dvec3(87.5, 60.1, 30.9));
  const Box crop{glm::min(a, b), glm::max(a, b)};
  ResidencyParams p;
  const BrickSet set = boxBricks(crop, p, level, 8);
  // Identity direction, unit spacing: samples in [20.3, 87.5] read voxels
  // [20, 88], bricks 2..11 along x; [11.6, 60.1] -> [11, 61], 1..7; [7.2,
  // 30.9] -> [7, 31], 0..3.
  EXPECT_EQ(set.size(), std::size_t(10 * 7 * 4));
  EXPECT_TRUE(set.contains({2, 1, 0}) && set.contains({11, 7, 3}));
  EXPECT_FALSE(set.contains({1, 1, 0}) || set.contains({12, 7, 3}));
  // Renders of the classical view with that crop are the same with garbage.
  RenderParams rp;
  rp.crop = crop;
  rp.tfMin = ph.meta.tfMin;
  rp.tfMax = ph.meta.tfMax;
  rp.opacityScale = 0.2;
  const Volume g = garbled(ph.volume, set, 255.0);
  Camera cam = test::classicalTestCamera(ph.volume);
  cam.width = 64;
  cam.height = 48;
  for (RenderMode m : {RenderMode::Dvr, RenderMode::Mip, RenderMode::Iso}) {
    rp.mode = m;
    const RenderParams use = rp;
    ResidencyParams q = ResidencyParams::forRender(use);
    const Volume& vol = q.gradients ? garbled(ph.volume, boxBricks(crop, q, level, 8), 255.0) : g;
    EXPECT_EQ(renderClassicalCpu(ph.volume, nullptr, cam, use).pixels,
              renderClassicalCpu(vol, nullptr, cam, use).pixels)
        << toString(m);
  }
  // A rotated grid: random points of crop ∩ box read only bricks of the set.
  Volume v({40, 36, 30}, VoxelType::U8);
  std::mt19937 rng(2);
  v.setDirection(test::randomRotation(rng));
  v.setSpacing({0.8, 0.5, 1.1});
  const dvec3 c = v.center();
  const Box rc{c - dvec3(6.0, 4.0, 5.0), c + dvec3(3.0, 7.0, 2.5)};
  const BrickSet rs = boxBricks(rc, p, sourceLevelOf(v), 4);
  BrickSet shape(v.dims(), 4);
  std::vector<std::uint8_t> mask(shape.totalBricks(), 0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int i = 0; i < 200000; ++i) {
    const dvec3 q = rc.lo + dvec3(uni(rng), uni(rng), uni(rng)) * (rc.hi - rc.lo);
    const dvec3 idx = v.physicalToIndex(q);
    if (glm::any(glm::lessThan(idx, dvec3(0.0))) ||
        glm::any(glm::greaterThan(idx, dvec3(v.dims() - 1))))
      continue;
    addReads(idx, v.dims(), false, shape, mask);
  }
  std::vector<std::uint64_t> keys;
  for (std::uint64_t k = 0; k < mask.size(); ++k)
    if (mask[k]) keys.push_back(k);
  const BrickSet reads = BrickSet::fromKeys(v.dims(), 4, keys);
  EXPECT_TRUE(rs.includes(reads));
  EXPECT_LE(double(rs.size()), 1.15 * double(reads.size()));
}

// ---- levels ----

TEST(Residency, CoarserLevelsByPhysicalCoordinates) {
  const Phantom& ph = cachedPhantom("scroll");
  const Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  const SourceLevel fine = sourceLevelOf(ph.volume);
  ResidencyParams p;
  p.gradients = true;
  const BrickSet f = shellBricks(shell, p, fine, 8);
  SourceLevel coarse = fine;
  for (int l = 1; l <= 2; ++l) {
    // OME-Zarr style: twice the spacing, the first voxel centre half a
    // (previous level's) voxel in; odd sizes reach past the fine box.
    coarse.dims = (coarse.dims + 1) / 2;
    coarse.origin += 0.5 * coarse.spacing;
    coarse.spacing *= 2.0;
    const BrickSet mapped = levelBricks(f, fine, p, coarse, 8, shellReach(shell, p));
    const BrickSet exact = shellBricks(shell, p, coarse, 8);
    EXPECT_TRUE(mapped.includes(exact)) << "level " << l;
    EXPECT_LE(mapped.size(), 2 * exact.size() + 4) << "level " << l;
    std::printf("[residency] scroll level %d: mapped %zu bricks, direct %zu, of %llu\n", l,
                mapped.size(), exact.size(), static_cast<unsigned long long>(exact.totalBricks()));
  }
  // The same geometry maps onto itself as a superset.
  EXPECT_TRUE(levelBricks(f, fine, p, fine, 8, shellReach(shell, p)).includes(f));
}

// A grid too large for the dense bitset (2^35 bricks) takes the hash sets:
// the same bricks, by coordinates, as a small grid holding the same shell.
TEST(Residency, HugeGridsMatchSmallOnes) {
  std::mt19937 rng(21);
  SourceLevel small;
  // The sheet is sized to a 48 x 40 x 44 volume; the small grid reaches 16
  // voxels past it, so that no brick of the sheet is clipped by either grid
  // (the sheet's random pose can poke a little out of its own volume).
  small.dims = {64, 56, 60};
  small.spacing = {0.5, 0.5, 0.75};
  small.origin = {-4.0, 1.0, 2.0};
  SourceLevel huge = small;
  huge.dims = {16384, 16384, 8192};
  Volume v(glm::ivec3(48, 40, 44), VoxelType::U8);
  v.setSpacing(small.spacing);
  v.setOrigin(small.origin);
  const Shell shell = wavySheet(v, rng, 1.5);
  ResidencyParams p;
  p.threads = 2;
  for (bool gradients : {false, true}) {
    p.gradients = gradients;
    const BrickSet a = shellBricks(shell, p, small, 4), b = shellBricks(shell, p, huge, 4);
    ASSERT_GT(a.size(), 0u);
    EXPECT_EQ(a.size(), b.size());
    bool same = true;
    for (std::uint64_t k : a.keys()) same = same && b.contains(a.brick(k));
    EXPECT_TRUE(same);
    // Mapped onto the huge level as well.
    const BrickSet m = levelBricks(a, small, p, huge, 8, shellReach(shell, p));
    EXPECT_GT(m.size(), 0u);
    for (std::uint64_t k : b.keys()) same = same && m.contains(b.brick(k) / 2);
    EXPECT_TRUE(same);
  }
}

TEST(Residency, BrickSetBasics) {
  BrickSet s = BrickSet::fromKeys({70, 33, 17}, 16, {5, 3, 5, 29});
  EXPECT_EQ(s.grid(), glm::ivec3(5, 3, 2));
  EXPECT_EQ(s.size(), 3u);
  EXPECT_EQ(s.brick(29), glm::ivec3(4, 2, 1));
  EXPECT_TRUE(s.contains({3, 0, 0}));
  EXPECT_FALSE(s.contains({4, 0, 0}) || s.contains({-1, 0, 0}) || s.contains({5, 0, 0}));
  EXPECT_EQ(s.voxelHi({4, 2, 1}), glm::ivec3(70, 33, 17));
  const ResidencyStats st = s.stats(2);
  EXPECT_EQ(st.totalBricks, 30u);
  EXPECT_EQ(st.bytes, 3u * 16 * 16 * 16 * 2);
  EXPECT_EQ(st.voxels, 16u * 16 * 16 * 2 + 6u * 1 * 1);
  EXPECT_EQ(s.mask()[29], 1);
  EXPECT_TRUE(BrickSet::all({70, 33, 17}, 16).includes(s));
  EXPECT_EQ(s.united(BrickSet::fromKeys({70, 33, 17}, 16, {0})).size(), 4u);
}

// ---- a large shell: time only ----

TEST(Residency, LargeSpiralShellTiming) {
  // A 14376 x 7888 x 8096 scan at 7.91 µm, bricks of 32, and a 1M-vertex
  // spiral sheet along z (the scroll's axis), 10 windings, ±10 voxels.
  const double s = 0.00791;
  SourceLevel level;
  level.dims = {14376, 7888, 8096};
  level.spacing = dvec3(s);
  const dvec3 centre = 0.5 * dvec3(level.dims) * s;
  const int nu = 4000, nv = 250;
  const double r0 = 4.0, r1 = 29.0, turns = 10.0;
  const double z0 = 0.05 * level.dims.z * s, z1 = 0.95 * level.dims.z * s;
  Shell shell;
  shell.mesh.curved.reserve(std::size_t(nu + 1) * (nv + 1));
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const double t = double(i) / nu, th = 2.0 * std::numbers::pi * turns * t;
      const double r = r0 + (r1 - r0) * t;
      shell.mesh.curved.emplace_back(centre.x + r * std::cos(th), centre.y + 0.9 * r * std::sin(th),
                                     z0 + (z1 - z0) * j / nv);
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const std::uint32_t a = std::uint32_t(j * (nu + 1) + i), b = a + 1,
                          c = a + std::uint32_t(nu + 1) + 1, d = a + std::uint32_t(nu + 1);
      shell.mesh.faces.push_back({a, b, c});
      shell.mesh.faces.push_back({a, c, d});
    }
  shell.front.assign(shell.mesh.curved.size(), 10 * s);
  shell.back.assign(shell.mesh.curved.size(), 10 * s);
  ResidencyParams p;
  p.gradients = true;
  const auto t0 = std::chrono::steady_clock::now();
  const BrickSet set = shellBricks(shell, p, level, 32);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ResidencyStats st = set.stats(2);
  std::printf(
      "[residency] %zu vertices, %zu faces on %dx%dx%d, bricks of 32: %.3f s, %llu of %llu bricks "
      "(%.2f %%), %.2f GiB of uint16\n",
      shell.vertexCount(), shell.mesh.faces.size(), level.dims.x, level.dims.y, level.dims.z, sec,
      static_cast<unsigned long long>(st.bricks), static_cast<unsigned long long>(st.totalBricks),
      100.0 * st.fraction, st.bytes / double(1ull << 30));
  // A naive streamer would load the shell's bounding box: nearly everything.
  glm::dvec3 lo, hi;
  shell.curvedBounds(lo, hi);
  std::uint64_t box = 1;
  for (int a = 0; a < 3; ++a) {
    const double r = 10 * s + 1.5 * s, b = 32 * s;
    const int b0 = std::max(0, int(std::floor((lo[a] - r) / b)));
    const int b1 = std::min(set.grid()[a] - 1, int(std::floor((hi[a] + r) / b)));
    box *= std::uint64_t(b1 - b0 + 1);
  }
  std::printf("[residency] the shell's bounding box: %llu bricks (%.1f %%)\n",
              static_cast<unsigned long long>(box), 100.0 * double(box) / double(st.totalBricks));
  EXPECT_GT(st.bricks, 0u);
  EXPECT_LT(st.fraction, 0.1);
  EXPECT_LT(double(st.bricks), 0.25 * double(box));
}

}  // namespace
}  // namespace thinvol
