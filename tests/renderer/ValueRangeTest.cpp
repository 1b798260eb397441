// Real scans' values on the GPU against the CPU reference: the scroll stored
// as uint8, uint16, int16 and float32 with a narrow window inside a wide
// value range (outlier voxels at the type's extremes, far from the sheet),
// every mode, dvr with and without pre-integration, RMSE <= 1/255; the
// pre-integrated image of a constant uint16 volume equals the post-
// classified one. Non-finite voxels (NaN, +-Inf) are missing data: a float
// volume with them in the air around the sheet renders exactly as without
// them (CPU) and the GPU equals the CPU.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "MarchTestUtil.hpp"
#include "RendererTestUtil.hpp"
#include "renderer/Renderer.hpp"
#include "scene/CpuRenderer.hpp"

namespace thinvol::gpu {
namespace {

using namespace thinvol::test;

// 8-bit units: GPU = CPU to 1/255 is asked; lavapipe measures <= 0.010
// (float32 values near 1000 lose bits in float), bounded at 5x that.
constexpr double kMaxRmse = 0.05;

struct TypeCase {
  VoxelType type;
  double scale, offset;  // stored = phantom * scale + offset
  double low, high;      // outliers in two corners (the data's range)
};

const TypeCase kTypes[] = {
    {VoxelType::U8, 1.0, 0.0, 0.0, 255.0},
    {VoxelType::U16, 2.0, 30000.0, 0.0, 65535.0},
    {VoxelType::I16, 2.0, -500.0, -32768.0, 32767.0},
    {VoxelType::F32, 0.01, 1000.0, -1.0e6, 1.0e6},
};

Volume retyped(const Volume& src, const TypeCase& k) {
  const glm::ivec3 far = src.dims() - 1;
  return retypedVolume(src, k.type, [&](int x, int y, int z, double v) {
    if (x == 0 && y == 0 && z == 0) return k.low;
    if (glm::ivec3(x, y, z) == far) return k.high;
    return v * k.scale + k.offset;
  });
}

RenderParams scaled(RenderParams p, const TypeCase& k) {
  p.tfMin = p.tfMin * k.scale + k.offset;
  p.tfMax = p.tfMax * k.scale + k.offset;
  p.iso = p.iso * k.scale + k.offset;
  return p;
}

// Every mode, dvr with and without pre-integration: f(params scaled to k,
// prefix + the mode's name).
template <class F>
void forEachMarch(const Phantom& ph, const TypeCase& k, const std::string& prefix, F f) {
  for (RenderMode m : kAllModes)
    for (bool pre : {false, true}) {
      if (pre && m != RenderMode::Dvr) continue;
      RenderParams p = scaled(phantomParams(ph, m), k);
      p.preintegrated = pre;
      f(p, prefix + std::string(toString(m)) + (pre ? "_preintegrated" : ""));
    }
}

class ValueRangeTest : public ValidatedRendererTest {
 protected:
  // GPU vs CPU of the thin view; returns the CPU image.
  ImageRGBA expectMatch(const Volume& v, const Shell& shell, const Camera& cam,
                        const RenderParams& p, const std::string& name) {
    EXPECT_TRUE(renderer_->setVolume(v).ok()) << name;
    EXPECT_TRUE(renderer_->setShell(shell).ok()) << name;
    auto gpu = renderer_->renderThin(cam, p);
    EXPECT_TRUE(gpu.ok()) << name;
    ImageRGBA cpu = renderThinCpu(v, shell, cam, p, {});
    if (!gpu.ok()) return cpu;
    const ImageDiff d = compareImages(*gpu, cpu);
    std::printf("  %-34s gpu vs cpu: rmse %.3f  max %6.2f (8-bit units)\n", name.c_str(), d.rmse,
                d.maxAbs);
    RecordProperty(name + "_rmse", std::to_string(d.rmse));
    EXPECT_LE(d.rmse, kMaxRmse) << name << ": max abs " << d.maxAbs;
    return cpu;
  }
};

TEST_F(ValueRangeTest, EveryTypeAndModeWithANarrowWindowMatchesCpuReference) {
  const Phantom& ph = cachedPhantom("scroll");
  const Shell shell = phantomShell(ph);
  const Camera cam = fitCamera(shell, 80);
  for (const TypeCase& k : kTypes) {
    const Volume v = retyped(ph.volume, k);
    forEachMarch(ph, k, "scroll_" + std::string(toString(k.type)) + "_",
                 [&](const RenderParams& p, const std::string& name) {
                   const ImageRGBA cpu = expectMatch(v, shell, cam, p, name);
                   EXPECT_GT(coverage(cpu), 0.05) << name << ": nothing drawn";
                 });
  }
}

// A constant uint16 value inside a 400-wide window: pre-integrated dvr
// equals post-classified dvr (a table over the data's 0..65535 range gave
// 5x the opacity), on both renderers.
TEST_F(ValueRangeTest, ConstantUint16ValuePreintegratedEqualsPostClassified) {
  const Phantom& ph = cachedPhantom("scroll");
  const Shell shell = phantomShell(ph);
  const Camera cam = fitCamera(shell, 64);
  const Volume v = retyped(ph.volume, {VoxelType::U16, 0.0, 30025.0, 0.0, 65535.0});
  RenderParams p = phantomParams(ph, RenderMode::Dvr);
  p.tfMin = 29825.0;
  p.tfMax = 30225.0;
  p.opacityScale = 0.05;
  const ImageRGBA post = expectMatch(v, shell, cam, p, "constant_uint16_post");
  p.preintegrated = true;
  const ImageRGBA pre = expectMatch(v, shell, cam, p, "constant_uint16_preintegrated");
  double sumPost = 0.0, sumPre = 0.0;
  for (std::size_t i = 0; i < post.pixels.size(); ++i) {
    sumPost += post.pixels[i].a;
    sumPre += pre.pixels[i].a;
  }
  std::printf("  constant 30025, window 400: mean alpha post %.5f, pre-integrated %.5f\n",
              sumPost / double(post.pixels.size()), sumPre / double(pre.pixels.size()));
  ASSERT_GT(sumPost, 0.0);
  EXPECT_NEAR(sumPre / sumPost, 1.0, 0.01);
  EXPECT_LE(compareImages(pre, post).rmse, 0.1);
}

// NaN and +-Inf voxels wherever the scroll's air is at least 3 voxels from
// any material (every second voxel there): samples that touch them are
// missing, and since the air around them is transparent, below the iso
// value and below mip's maximum anyway, the CPU image equals that of the
// volume without them, bit for bit; the GPU equals the CPU. Before: dvr
// turned such pixels opaque (min(1, NaN) = 1), iso counted NaN as a hit.
TEST_F(ValueRangeTest, NonFiniteVoxelsAreMissingData) {
  const Phantom& ph = cachedPhantom("scroll");
  const Shell shell = phantomShell(ph);
  const Camera cam = fitCamera(shell, 80);
  const TypeCase k{VoxelType::F32, 1.0 / 255.0, 0.0, 0.0, 1.0};
  const Volume clean = retyped(ph.volume, k);
  Volume holes = clean;
  const glm::ivec3 d = clean.dims();
  const RenderParams p0 = scaled(phantomParams(ph, RenderMode::Dvr), k);
  const double air = std::min(p0.tfMin, scaled(phantomParams(ph, RenderMode::Iso), k).iso);
  // Distance-3 neighbourhood maximum, separably.
  std::vector<float> m(clean.voxelCount());
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) m[clean.linearIndex(x, y, z)] = float(clean.voxel(x, y, z));
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<float> out(m.size());
    for (int z = 0; z < d.z; ++z)
      for (int y = 0; y < d.y; ++y)
        for (int x = 0; x < d.x; ++x) {
          glm::ivec3 c(x, y, z);
          float best = -std::numeric_limits<float>::infinity();
          for (int o = -3; o <= 3; ++o) {
            glm::ivec3 q = c;
            q[axis] = std::clamp(q[axis] + o, 0, d[axis] - 1);
            best = std::max(best, m[clean.linearIndex(q.x, q.y, q.z)]);
          }
          out[clean.linearIndex(x, y, z)] = best;
        }
    m.swap(out);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = HUGE_VAL;
  std::size_t marked = 0;
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x)
        if (m[clean.linearIndex(x, y, z)] < air && (x + y + z) % 2 == 0) {
          const int which = (x + 2 * y) % 3;
          holes.setVoxel(x, y, z, which == 0 ? nan : which == 1 ? inf : -inf);
          ++marked;
        }
  holes.updateStatistics();
  ASSERT_EQ(holes.nonFiniteCount(), marked);
  ASSERT_GT(marked, clean.voxelCount() / 10) << "the test needs much air";
  EXPECT_TRUE(std::isfinite(holes.valueRange().first) && std::isfinite(holes.valueRange().second));
  forEachMarch(ph, k, "scroll_nonfinite_", [&](const RenderParams& p, const std::string& name) {
    const ImageRGBA withHoles = expectMatch(holes, shell, cam, p, name);
    const ImageRGBA without = renderThinCpu(clean, shell, cam, p, {});
    EXPECT_EQ(compareImages(withHoles, without).maxAbs, 0.0) << name << ": cpu";
    EXPECT_GT(coverage(without), 0.05) << name;
  });
}

}  // namespace
}  // namespace thinvol::gpu
