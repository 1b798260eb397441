// Empty-space skipping (RenderParams::emptySpaceSkipping) leaves the image
// unchanged: every mode × every phantom, thin (--fit with the phantom's
// front/back and with segments longer than a brick, where the thin pass
// skips too; an oblique perspective view, dvr and iso) and classical views, post-classified and
// pre-integrated dvr, ESS on vs off equal to 1e-6 per channel. A transfer function that makes every
// brick empty gives an empty picture either way, and a window that leaves every brick non-empty
// changes nothing. The renderer counts the pixels whose march skipped
// (GpuRenderStats::skippingPixels): none with skipping off or with no
// empty brick, some wherever a classical ray crosses empty bricks.
#include <gtest/gtest.h>

#include "MarchTestUtil.hpp"
#include "RendererTestUtil.hpp"
#include "renderer/Renderer.hpp"

namespace thinvol::gpu {
namespace {

using namespace thinvol::test;

constexpr double kMaxDiff = 1e-6;

class SkippingTest : public ValidatedRendererTest {
 protected:
  // Renders with skipping on and off; returns the "on" image, and the
  // pixels that skipped with it on in skipped_ (none may with it off).
  ImageRGBA expectSame(const Camera& cam, RenderParams p, bool thin, const std::string& name) {
    GpuRenderStats sOn, sOff;
    p.emptySpaceSkipping = true;
    auto on = thin ? renderer_->renderThin(cam, p, &sOn) : renderer_->renderClassical(cam, p, &sOn);
    p.emptySpaceSkipping = false;
    auto off =
        thin ? renderer_->renderThin(cam, p, &sOff) : renderer_->renderClassical(cam, p, &sOff);
    EXPECT_TRUE(on.ok() && off.ok()) << name;
    if (!on.ok() || !off.ok()) return {};
    const double d = maxChannelDiff(*on, *off);
    skipped_ = double(sOn.skippingPixels) / double(on->pixels.size());
    std::printf("  %-36s ess on vs off: max %.2e  coverage %.2f  skipping %.2f of the pixels\n",
                name.c_str(), d, coverage(*off), skipped_);
    EXPECT_LE(d, kMaxDiff) << name;
    EXPECT_EQ(sOff.skippingPixels, 0u) << name << ": skipping off";
    return std::move(*on);
  }
  double skipped_ = 0.0;
};

class SkippingPhantomTest : public SkippingTest,
                            public ::testing::WithParamInterface<std::string> {};

TEST_P(SkippingPhantomTest, ImageIsUnchangedInEveryModeAndView) {
  const Phantom& ph = cachedPhantom(GetParam());
  Shell shell = phantomShell(ph);
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  const Camera fit = fitCamera(shell, 80), oblique = obliqueCamera(shell, 48, 36);
  const Camera classical = classicalTestCamera(ph.volume);
  for (RenderMode m : kAllModes) {
    const std::string name = GetParam() + "_" + std::string(toString(m));
    RenderParams p = phantomParams(ph, m);
    ImageRGBA img = expectSame(fit, p, true, name + "_fit");
    EXPECT_GT(coverage(img), 0.01) << name << ": nothing drawn";
    expectSame(classical, p, false, name + "_context");
    if (m == RenderMode::Dvr || m == RenderMode::Iso)
      expectSame(oblique, p, true, name + "_oblique");
    p.drawSurface = false;
    if (m == RenderMode::Dvr || m == RenderMode::Mip) {
      expectSame(classical, p, false, name + "_context_volume");
      // The box's air around the sheet is empty bricks: rays through it skip.
      if (m == RenderMode::Dvr) {
        EXPECT_GT(skipped_, 0.05) << name << ": nothing skipped";
      }
    }
  }
  // Thin segments longer than a brick, where the thin pass skips too.
  const double deep = 14.0 * ph.volume.minSpacing();
  ASSERT_TRUE(renderer_->setShell(Shell::build(ph.mesh, deep, deep)).ok());
  for (RenderMode m : kAllModes) {
    expectSame(fit, phantomParams(ph, m), true,
               GetParam() + "_" + std::string(toString(m)) + "_deep_fit");
    if (m == RenderMode::Dvr) {
      EXPECT_GT(skipped_, 0.1) << GetParam() << ": the deep thin view skipped nothing";
    }
  }
  RenderParams p = phantomParams(ph, RenderMode::Dvr);
  p.preintegrated = true;
  expectSame(fit, p, true, GetParam() + "_preintegrated_deep_fit");
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  expectSame(fit, p, true, GetParam() + "_preintegrated_fit");
  p.drawSurface = false;
  expectSame(classical, p, false, GetParam() + "_preintegrated_context");
  // A finer step (more samples per brick) and a window above most bricks.
  p = phantomParams(ph, RenderMode::Dvr);
  p.stepVoxels = 0.2;
  p.tfMin = 0.5 * (ph.meta.tfMin + ph.meta.tfMax);
  p.drawSurface = false;
  expectSame(classical, p, false, GetParam() + "_narrow_window_context");
  EXPECT_GT(skipped_, 0.05) << GetParam() << ": nothing skipped";
}

INSTANTIATE_TEST_SUITE_P(Phantoms, SkippingPhantomTest,
                         ::testing::Values("scroll", "papyrus", "dome", "battery"),
                         [](const auto& info) { return info.param; });

TEST_F(SkippingTest, WindowAboveEveryBrickGivesAnEmptyPicture) {
  const Phantom& ph = cachedPhantom("dome");
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  Camera cam = classicalTestCamera(ph.volume);
  RenderParams p = phantomParams(ph, RenderMode::Dvr);
  p.drawSurface = false;
  auto [lo, hi] = ph.volume.valueRange();
  p.tfMin = hi;  // every value <= tfMin: transparent
  p.tfMax = hi + 10.0;
  ImageRGBA img = expectSame(cam, p, false, "dome_window_above_max");
  EXPECT_EQ(coverage(img), 0.0);
  EXPECT_GT(skipped_, 0.15) << "every ray in the box skips";
  p.mode = RenderMode::Iso;
  p.iso = hi + 1.0;
  img = expectSame(cam, p, false, "dome_iso_above_max");
  EXPECT_EQ(coverage(img), 0.0);
  // A window below every value: no brick is empty, skipping never applies.
  p.mode = RenderMode::Dvr;
  p.tfMin = lo - 20.0;
  p.tfMax = hi;
  p.opacityScale = 0.05;
  img = expectSame(cam, p, false, "dome_window_below_min");
  EXPECT_GT(coverage(img), 0.15);  // the volume box's share of the picture
  EXPECT_EQ(skipped_, 0.0) << "no brick is empty";
}

}  // namespace
}  // namespace thinvol::gpu
