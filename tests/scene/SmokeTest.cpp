#include <gtest/gtest.h>

#include "scene/Volume.hpp"

TEST(Volume, TrilinearAtCentres) {
  thinvol::Volume v({2, 2, 2}, thinvol::VoxelType::U8);
  v.setVoxel(1, 0, 0, 100);
  EXPECT_DOUBLE_EQ(v.sampleIndex({0.5, 0, 0}), 50.0);
}
