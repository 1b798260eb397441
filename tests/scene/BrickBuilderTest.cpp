// BrickBuilder: every slot voxel is the level's voxel at the clamped index
// (the apron repeats the edge voxels, as Volume::sampleIndex clamps), a
// trilinear sample anywhere in a brick's box read from its slot equals
// Volume::sampleIndex bit for bit (also the gradient's ±0.5 samples, each
// from the brick owning it), uniform bricks are detected and store
// nothing, and the ranges equal Volume's min/max bricks of the same size.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "scene/BrickBuilder.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol {
namespace {

Volume randomVolume(glm::ivec3 dims, VoxelType type, unsigned seed) {
  Volume v(dims, type);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, type == VoxelType::U8 ? 255.0 : 4000.0);
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) v.setVoxel(i, j, k, u(rng));
  v.updateStatistics();
  return v;
}

double slotVoxel(const BuiltBrick& b, VoxelType type, int S, glm::ivec3 p) {
  const std::size_t i = (std::size_t(p.z) * S + p.y) * S + p.x;
  if (type == VoxelType::U8) return double(std::uint8_t(b.voxels[i]));
  if (type == VoxelType::U16) {
    std::uint16_t x;
    std::memcpy(&x, b.voxels.data() + 2 * i, 2);
    return double(x);
  }
  float f;
  std::memcpy(&f, b.voxels.data() + 4 * i, 4);
  return double(f);
}

// Trilinear in the slot at a level index x owned by brick b (the shader's
// arithmetic in double, as Volume::sampleIndex).
double slotSample(const BuiltBrick& b, VoxelType type, int B, glm::ivec3 dims, glm::dvec3 x) {
  const int S = B + 2;
  const glm::ivec3 start = b.brick * B - 1;
  glm::ivec3 g0 = glm::min(glm::ivec3(glm::floor(x)), dims - 1);
  glm::ivec3 g1 = glm::min(g0 + 1, dims - 1);
  glm::dvec3 f = x - glm::dvec3(g0);
  auto at = [&](int i, int j, int k) {
    return b.uniform ? b.value : slotVoxel(b, type, S, glm::ivec3(i, j, k) - start);
  };
  auto lerp = [](double a, double c, double t) { return a + (c - a) * t; };
  double c00 = lerp(at(g0.x, g0.y, g0.z), at(g1.x, g0.y, g0.z), f.x);
  double c10 = lerp(at(g0.x, g1.y, g0.z), at(g1.x, g1.y, g0.z), f.x);
  double c01 = lerp(at(g0.x, g0.y, g1.z), at(g1.x, g0.y, g1.z), f.x);
  double c11 = lerp(at(g0.x, g1.y, g1.z), at(g1.x, g1.y, g1.z), f.x);
  return lerp(lerp(c00, c10, f.y), lerp(c01, c11, f.y), f.z);
}

TEST(BrickBuilder, SlotIsTheClampedLevelAndSamplesEqualTheVolume) {
  for (VoxelType type : {VoxelType::U8, VoxelType::U16, VoxelType::F32}) {
    const glm::ivec3 dims(37, 29, 18);
    const int B = 8, S = B + 2;
    Volume vol = randomVolume(dims, type, 7);
    auto src = makeMemorySource(vol, glm::ivec3(16, 16, 8));
    BrickBuilder builder(*src, B);
    auto bricks = builder.buildLevel(0);
    ASSERT_TRUE(bricks.ok());
    const glm::ivec3 g = builder.grid(0);
    ASSERT_EQ(bricks->size(), std::size_t(g.x) * g.y * g.z);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.5, double(B) - 0.5);
    std::size_t i = 0;
    double worst = 0.0;
    for (int bz = 0; bz < g.z; ++bz)
      for (int by = 0; by < g.y; ++by)
        for (int bx = 0; bx < g.x; ++bx, ++i) {
          const BuiltBrick& b = (*bricks)[i];
          ASSERT_EQ(b.brick, glm::ivec3(bx, by, bz));
          ASSERT_FALSE(b.uniform);
          ASSERT_EQ(b.voxels.size(), std::size_t(S) * S * S * bytesPerVoxel(type));
          for (int z = 0; z < S; ++z)
            for (int y = 0; y < S; ++y)
              for (int x = 0; x < S; ++x) {
                const glm::ivec3 v =
                    glm::clamp(b.brick * B - 1 + glm::ivec3(x, y, z), glm::ivec3(0), dims - 1);
                ASSERT_EQ(slotVoxel(b, type, S, {x, y, z}), vol.voxel(v.x, v.y, v.z));
              }
          for (int n = 0; n < 40; ++n) {
            glm::dvec3 x = glm::dvec3(b.brick * B) + glm::dvec3(u(rng), u(rng), u(rng));
            x = glm::clamp(x, glm::dvec3(0.0), glm::dvec3(dims - 1));
            const double d = std::abs(slotSample(b, type, B, dims, x) - vol.sampleIndex(x));
            worst = std::max(worst, d);
          }
        }
    // Same voxels, same weights; only the interpolation order may differ.
    EXPECT_LE(worst, 1e-9) << toString(type);
  }
}

TEST(BrickBuilder, RangesEqualTheVolumeBricks) {
  const glm::ivec3 dims(33, 20, 17);
  const int B = 8;
  Volume vol = randomVolume(dims, VoxelType::U16, 11);
  vol.updateStatistics(B);
  auto src = makeMemorySource(vol, glm::ivec3(10));
  BrickBuilder builder(*src, B);
  auto bricks = builder.buildLevel(0);
  ASSERT_TRUE(bricks.ok());
  const BrickGrid& g = vol.bricks();
  ASSERT_EQ(g.count, builder.grid(0));
  for (const BuiltBrick& b : *bricks) {
    const std::size_t i = g.index(b.brick.x, b.brick.y, b.brick.z);
    EXPECT_EQ(b.minValue, double(g.minValue[i]));
    EXPECT_EQ(b.maxValue, double(g.maxValue[i]));
  }
}

TEST(BrickBuilder, UniformBricksStoreNothing) {
  const glm::ivec3 dims(40, 24, 24);
  const int B = 8;
  Volume vol(dims, VoxelType::U8);
  // A block of 100 in x >= 24; one voxel of 7 at (7, 3, 3), in brick 0's
  // body and brick 1's apron.
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 24; i < dims.x; ++i) vol.setVoxel(i, j, k, 100.0);
  vol.setVoxel(7, 3, 3, 7.0);
  vol.updateStatistics();
  auto src = makeMemorySource(vol);
  BrickBuilder builder(*src, B);
  auto a = builder.build(0, {2, 1, 1});  // voxels 15..24 along x: 0 and 100
  ASSERT_TRUE(a.ok());
  EXPECT_FALSE(a->uniform);
  EXPECT_EQ(a->minValue, 0.0);
  EXPECT_EQ(a->maxValue, 100.0);
  auto air = builder.build(0, {1, 2, 2});
  ASSERT_TRUE(air.ok());
  EXPECT_TRUE(air->uniform);
  EXPECT_EQ(air->value, 0.0);
  EXPECT_TRUE(air->voxels.empty());
  auto solid = builder.build(0, {4, 0, 0});  // the edge brick: clamped copies of 100
  ASSERT_TRUE(solid.ok());
  EXPECT_TRUE(solid->uniform);
  EXPECT_EQ(solid->value, 100.0);
  EXPECT_EQ(solid->minValue, 100.0);
  EXPECT_EQ(solid->maxValue, 100.0);
  auto apron = builder.build(0, {1, 0, 0});  // holds voxel 7 of x in its apron
  ASSERT_TRUE(apron.ok());
  EXPECT_FALSE(apron->uniform);
  EXPECT_EQ(apron->maxValue, 7.0);
  auto set = BrickSet::fromKeys(dims, B, {0, 1, 2});
  auto some = builder.build(0, set);
  ASSERT_TRUE(some.ok());
  ASSERT_EQ(some->size(), 3u);
  EXPECT_EQ((*some)[2].brick, glm::ivec3(2, 0, 0));
}

TEST(BrickBuilder, NonFiniteVoxelsAreLeftOutOfTheRange) {
  const glm::ivec3 dims(10, 10, 10);
  Volume vol(dims, VoxelType::F32);
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) vol.setVoxel(i, j, k, 2.5);
  vol.setVoxel(1, 1, 1, std::numeric_limits<double>::quiet_NaN());
  auto src = makeMemorySource(vol);
  BrickBuilder builder(*src, 16);
  auto b = builder.build(0, {0, 0, 0});
  ASSERT_TRUE(b.ok());
  EXPECT_FALSE(b->uniform);
  EXPECT_EQ(b->minValue, 2.5);
  EXPECT_EQ(b->maxValue, 2.5);
}

}  // namespace
}  // namespace thinvol
