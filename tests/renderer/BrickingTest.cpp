// Bricking: a volume split into several texture pieces (one shared voxel
// between neighbours) renders as the unsplit one, thin and classical views;
// the split follows RendererOptions::volumeLimits (at most 80 voxels per
// axis here: every phantom into >= 4 pieces; or a byte limit), and a volume
// that needs more pieces than the shaders take is Unsupported.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <tuple>

#include "MarchTestUtil.hpp"
#include "RendererTestUtil.hpp"
#include "renderer/Renderer.hpp"

namespace thinvol::gpu {
namespace {

using namespace thinvol::test;

// A second validated renderer whose volume pieces are at most 80 voxels
// (or maxBytes) per piece.
Renderer* splitRenderer(std::uint32_t maxDim, VkDeviceSize maxBytes, bool hardware = false) {
  static std::map<std::tuple<std::uint32_t, VkDeviceSize, bool>, std::unique_ptr<Renderer>> cache;
  auto& slot = cache[{maxDim, maxBytes, hardware}];
  if (!slot) {
    RendererOptions o;
    o.instance.validation = true;
    o.hardwareTrilinear = hardware;
    o.volumeLimits.maxDim = maxDim;
    o.volumeLimits.maxPieceBytes = maxBytes;
    auto r = Renderer::create(o);
    if (r) slot = std::move(*r);
  }
  return slot.get();
}

class BrickingTest : public ValidatedRendererTest {
 protected:
  void expectSameAsUnsplit(Renderer& split, const Phantom& ph, const std::string& name) {
    const std::uint32_t w0 = split.instance().warningCount(), e0 = split.instance().errorCount();
    Shell shell = phantomShell(ph);
    ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
    ASSERT_TRUE(renderer_->setShell(shell).ok());
    ASSERT_EQ(renderer_->volumePieces(), 1);
    auto up = split.setVolume(ph.volume);
    ASSERT_TRUE(up.ok()) << up.error().message();
    ASSERT_TRUE(split.setShell(shell).ok());
    std::printf("  %s: %d texture pieces\n", name.c_str(), split.volumePieces());
    EXPECT_GE(split.volumePieces(), 4) << name;
    const Camera fit = fitCamera(shell, 80), classical = classicalTestCamera(ph.volume);
    for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso, RenderMode::Mip}) {
      RenderParams p = phantomParams(ph, m);
      for (bool thin : {true, false}) {
        auto a = thin ? renderer_->renderThin(fit, p) : renderer_->renderClassical(classical, p);
        auto b = thin ? split.renderThin(fit, p) : split.renderClassical(classical, p);
        ASSERT_TRUE(a.ok() && b.ok());
        ImageDiff d = compareImages(*a, *b);  // 8-bit units
        const std::string what =
            name + "_" + std::string(toString(m)) + (thin ? "_fit" : "_context");
        std::printf("  %-28s split vs one texture: rmse %.2e  max %.2e (8-bit units)\n",
                    what.c_str(), d.rmse, d.maxAbs);
        EXPECT_LE(d.rmse / 255.0, 1e-4) << what;
        EXPECT_GT(coverage(*a), 0.01) << what << ": nothing drawn";
      }
    }
    EXPECT_EQ(split.instance().warningCount(), w0) << "validation warnings";
    EXPECT_EQ(split.instance().errorCount(), e0) << "validation errors";
  }
};

class BrickingPhantomTest : public BrickingTest,
                            public ::testing::WithParamInterface<std::string> {};

TEST_P(BrickingPhantomTest, SplitByDimensionRendersAsOneTexture) {
  Renderer* split = splitRenderer(80, 0);
  ASSERT_NE(split, nullptr);
  expectSameAsUnsplit(*split, cachedPhantom(GetParam()), GetParam());
}

INSTANTIATE_TEST_SUITE_P(Phantoms, BrickingPhantomTest,
                         ::testing::Values("scroll", "papyrus", "dome", "battery"),
                         [](const auto& info) { return info.param; });

TEST_F(BrickingTest, SplitByBytesRendersAsOneTexture) {
  // The dome's 150 x 150 x 56 bytes (1.26 MB) in pieces of at most 400 kB.
  Renderer* split = splitRenderer(0, 400 * 1000);
  ASSERT_NE(split, nullptr);
  expectSameAsUnsplit(*split, cachedPhantom("dome"), "dome_bytes");
}

// With hardware trilinear filtering (normalised coordinates in each piece,
// clamp to edge at its faces) the split matches the unsplit hardware image
// up to the filter's own weight quantisation (8 fractional bits on llvmpipe:
// the same point has other coordinates in a piece, so a weight may round
// the other way): RMSE <= 0.25/255.
TEST_F(BrickingTest, HardwareFilteringAcrossSeamsEqualsOneTexture) {
  Renderer* one = splitRenderer(0, 0, true);
  Renderer* split = splitRenderer(80, 0, true);
  ASSERT_TRUE(one && split);
  const Phantom& ph = cachedPhantom("dome");
  Shell shell = phantomShell(ph);
  for (Renderer* r : {one, split}) {
    ASSERT_TRUE(r->setVolume(ph.volume).ok());
    ASSERT_TRUE(r->setShell(shell).ok());
  }
  EXPECT_EQ(one->volumePieces(), 1);
  EXPECT_EQ(split->volumePieces(), 4);
  const Camera fit = fitCamera(shell, 80), classical = classicalTestCamera(ph.volume);
  for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso}) {
    RenderParams p = phantomParams(ph, m);
    auto a = one->renderThin(fit, p), b = split->renderThin(fit, p);
    auto c = one->renderClassical(classical, p), d = split->renderClassical(classical, p);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok() && d.ok());
    const double thin = compareImages(*a, *b).rmse, context = compareImages(*c, *d).rmse;
    std::printf("  hardware filtering, %s: split vs one texture rmse thin %.2e, classical %.2e\n",
                std::string(toString(m)).c_str(), thin, context);
    EXPECT_LE(thin, 0.25);  // 8-bit units
    EXPECT_LE(context, 0.25);
  }
  for (Renderer* r : {one, split}) {
    EXPECT_EQ(r->instance().warningCount(), 0u);
    EXPECT_EQ(r->instance().errorCount(), 0u);
  }
}

TEST_F(BrickingTest, VolumeJustOverTheImageLimitIsSplitInTwo) {
  const std::uint32_t maxDim = renderer_->device().properties().limits.maxImageDimension3D;
  Volume v(glm::ivec3(int(maxDim) + 1, 2, 2), VoxelType::U8);
  v.updateStatistics();
  auto r = renderer_->setVolume(v);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(renderer_->volumePieces(), 2);
}

TEST_F(BrickingTest, VolumeBeyondWhatPiecesCoverIsUnsupported) {
  const std::uint32_t maxDim = renderer_->device().properties().limits.maxImageDimension3D;
  // 8 maxDim cells along x need 9 pieces of maxDim voxels: more than 8.
  Volume v(glm::ivec3(8 * int(maxDim) + 1, 1, 1), VoxelType::U8);
  auto r = renderer_->setVolume(v);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::Unsupported);
  EXPECT_NE(r.error().message().find("volume too large for the GPU"), std::string::npos)
      << r.error().message();
  EXPECT_NE(r.error().message().find("9 texture pieces"), std::string::npos) << r.error().message();
}

}  // namespace
}  // namespace thinvol::gpu
