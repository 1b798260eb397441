// Volume: physical space (spec §2), trilinear sampling, gradient, value range,
// and the min/max brick grid that empty-space skipping relies on.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "TestMeshes.hpp"
#include "scene/Volume.hpp"

namespace thinvol {
namespace {

TEST(Volume, PhysicalSpaceFollowsItk) {
  Volume v({4, 5, 6}, VoxelType::I16);
  std::mt19937 rng(1);
  glm::dmat3 d = test::randomRotation(rng);
  v.setDirection(d);
  v.setSpacing({0.5, 2.0, 1.5});
  v.setOrigin({10, -20, 30});
  glm::dvec3 idx(1, 2, 3);
  glm::dvec3 expected = glm::dvec3(10, -20, 30) + d * glm::dvec3(0.5 * 1, 2.0 * 2, 1.5 * 3);
  EXPECT_NEAR(glm::length(v.indexToPhysical(idx) - expected), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(v.physicalToIndex(expected) - idx), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(v.minSpacing(), 0.5);
}

TEST(Volume, TypesStoreClampedAndRounded) {
  Volume u8({2, 1, 1}, VoxelType::U8), i16({2, 1, 1}, VoxelType::I16);
  u8.setVoxel(0, 0, 0, 300.0);
  u8.setVoxel(1, 0, 0, 2.6);
  EXPECT_EQ(u8.voxel(0, 0, 0), 255.0);
  EXPECT_EQ(u8.voxel(1, 0, 0), 3.0);
  i16.setVoxel(0, 0, 0, -40000.0);
  EXPECT_EQ(i16.voxel(0, 0, 0), -32768.0);
  EXPECT_EQ(bytesPerVoxel(VoxelType::F32), 4u);
  EXPECT_EQ(toString(VoxelType::U16), "uint16");
}

TEST(Volume, TrilinearReproducesLinearFields) {
  // Trilinear interpolation is exact for a*x + b*y + c*z + d (inside the box)
  // and clamps to the edge outside it.
  Volume v({5, 4, 3}, VoxelType::F32);
  auto f = [](double x, double y, double z) { return 2.0 * x - 3.0 * y + 0.5 * z + 7.0; };
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i) v.setVoxel(i, j, k, f(i, j, k));
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> ux(0, 4), uy(0, 3), uz(0, 2);
  for (int n = 0; n < 200; ++n) {
    glm::dvec3 p(ux(rng), uy(rng), uz(rng));
    EXPECT_NEAR(v.sampleIndex(p), f(p.x, p.y, p.z), 1e-5);
  }
  EXPECT_NEAR(v.sampleIndex({-3, 0, 0}), f(0, 0, 0), 1e-6);
  EXPECT_NEAR(v.sampleIndex({9, 3, 2}), f(4, 3, 2), 1e-6);
}

TEST(Volume, GradientInPhysicalUnits) {
  Volume v({8, 8, 8}, VoxelType::F32);
  v.setSpacing({0.5, 1.0, 2.0});
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) v.setVoxel(i, j, k, 3.0 * i + 1.0 * j - 2.0 * k);
  // Value per mm: 3 / 0.5, 1 / 1, -2 / 2.
  glm::dvec3 g = v.gradientPhysical(v.indexToPhysical({3.3, 4.1, 2.7}));
  EXPECT_NEAR(g.x, 6.0, 1e-4);
  EXPECT_NEAR(g.y, 1.0, 1e-4);
  EXPECT_NEAR(g.z, -1.0, 1e-4);
}

TEST(Volume, BrickRangesBoundEveryTrilinearSample) {
  Volume v({37, 21, 18}, VoxelType::U8);
  std::mt19937 rng(3);
  for (int k = 0; k < 18; ++k)
    for (int j = 0; j < 21; ++j)
      for (int i = 0; i < 37; ++i) v.setVoxel(i, j, k, double(rng() % 256));
  v.updateStatistics(8);
  const BrickGrid& g = v.bricks();
  EXPECT_EQ(g.count, glm::ivec3(5, 3, 3));
  auto [lo, hi] = v.valueRange();
  EXPECT_LE(lo, hi);
  std::uniform_real_distribution<double> ux(0, 36), uy(0, 20), uz(0, 17);
  for (int n = 0; n < 2000; ++n) {
    glm::dvec3 p(ux(rng), uy(rng), uz(rng));
    glm::ivec3 b = glm::ivec3(glm::floor(p)) / 8;  // the brick holding the sample's cell
    std::size_t bi = g.index(b.x, b.y, b.z);
    double s = v.sampleIndex(p);
    EXPECT_GE(s, g.minValue[bi] - 1e-4);
    EXPECT_LE(s, g.maxValue[bi] + 1e-4);
    EXPECT_GE(s, lo - 1e-4);
    EXPECT_LE(s, hi + 1e-4);
  }
}

}  // namespace
}  // namespace thinvol
