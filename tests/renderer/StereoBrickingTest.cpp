// The views and the marching features together: a stereo frame of a
// bricked volume (RendererOptions::volumeLimits forcing >= 4 texture
// pieces) with empty-space skipping on, multiview and one pass per eye,
// equals two single-view renders of the unsplit volume with skipping off,
// thin and classical views. Toggling skipping or pre-integration is a
// changed frame (RenderParams' ==). The validation layer is on in both
// renderers and any message fails the test.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "MarchTestUtil.hpp"
#include "RendererTestUtil.hpp"
#include "renderer/Renderer.hpp"

namespace thinvol::gpu {
namespace {

using namespace thinvol::test;

// Bricked = unsplit and skipping on = off hold to 1e-6 per channel
// (BrickingTest, SkippingTest), and so do multiview and a pass per eye
// against single views here (measured: identical pictures).
constexpr double kMaxDiff = 1e-6;

// A validated renderer whose volume pieces are at most 80 voxels per axis.
Renderer* splitRenderer() {
  static std::unique_ptr<Renderer> r = [] {
    RendererOptions o;
    o.instance.validation = true;
    o.volumeLimits.maxDim = 80;
    auto made = Renderer::create(o);
    return made ? std::move(*made) : std::unique_ptr<Renderer>();
  }();
  return r.get();
}

// A perspective view of M_flat from +z, slightly oblique (as ViewsTest's).
Camera thinPerspective(const Shell& shell, int width, int height) {
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  Camera cam;
  cam.width = width;
  cam.height = height;
  const glm::dvec3 c = 0.5 * (lo + hi);
  const double extent = std::max(hi.x - lo.x, hi.y - lo.y);
  cam.target = c;
  cam.eye = c + glm::dvec3(0.1 * extent, -0.15 * extent, 1.3 * extent);
  cam.fovYDegrees = 45.0;
  return cam;
}

class StereoBrickingTest : public ValidatedRendererTest {
 protected:
  void SetUp() override {
    ValidatedRendererTest::SetUp();
    if (IsSkipped()) return;
    split_ = splitRenderer();
    ASSERT_NE(split_, nullptr);
    w0_ = split_->instance().warningCount();
    e0_ = split_->instance().errorCount();
  }
  void TearDown() override {
    ValidatedRendererTest::TearDown();
    if (!split_) return;
    EXPECT_EQ(split_->instance().warningCount(), w0_) << "validation warnings (split renderer)";
    EXPECT_EQ(split_->instance().errorCount(), e0_) << "validation errors (split renderer)";
  }

  void load(const Phantom& ph, const Shell& shell) {
    ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
    ASSERT_TRUE(renderer_->setShell(shell).ok());
    ASSERT_EQ(renderer_->volumePieces(), 1);
    auto up = split_->setVolume(ph.volume);
    ASSERT_TRUE(up.ok()) << up.error().message();
    ASSERT_TRUE(split_->setShell(shell).ok());
    EXPECT_GE(split_->volumePieces(), 4);
  }

  // The pair on the split renderer with skipping on (multiview, then a pass
  // per eye) against each eye alone on the unsplit one with skipping off.
  void expectStereo(FrameKind kind, const Camera& centre, double ipd, RenderParams p,
                    const std::string& name) {
    const Camera left = centre.shifted(-0.5 * ipd), right = centre.shifted(0.5 * ipd);
    p.emptySpaceSkipping = false;
    ImageRGBA single[2];
    for (int e = 0; e < 2; ++e) {
      auto v = renderer_->renderViews(Frame{kind, {e == 0 ? left : right}, p});
      ASSERT_TRUE(v.ok()) << v.error().message();
      single[e] = std::move((*v)[0]);
      EXPECT_GT(coverage(single[e]), 0.02) << name << ": nothing drawn";
    }
    p.emptySpaceSkipping = true;
    for (bool multiview : {true, false}) {
      FrameStats st;
      auto pair = split_->renderViews(Frame{kind, {left, right}, p, multiview}, &st);
      ASSERT_TRUE(pair.ok()) << pair.error().message();
      EXPECT_FALSE(st.reused);
      for (int e = 0; e < 2; ++e) {
        const double d = maxChannelDiff((*pair)[e], single[e]);
        const std::string what =
            name + (multiview ? "_multiview" : "_twopass") + (e == 0 ? "_left" : "_right");
        std::printf("  %-44s %d pieces, ess on vs unsplit, off: max %.2e\n", what.c_str(),
                    split_->volumePieces(), d);
        EXPECT_LE(d, kMaxDiff) << what;
      }
    }
    EXPECT_GT(compareImages(single[0], single[1]).rmse, 1.0) << name << ": the eyes differ";
  }

  Renderer* split_ = nullptr;
  std::uint32_t w0_ = 0, e0_ = 0;
};

TEST_F(StereoBrickingTest, ThinStereoOfBrickedVolumeWithSkippingEqualsUnsplitSingleViews) {
  const Phantom& ph = cachedPhantom("dome");
  const Shell shell = phantomShell(ph);
  load(ph, shell);
  const Camera cam = thinPerspective(shell, 96, 72);
  const double ipd = 0.08 * glm::length(cam.eye - cam.target);
  for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso, RenderMode::Mip})
    expectStereo(FrameKind::Thin, cam, ipd, phantomParams(ph, m),
                 "dome_thin_" + std::string(toString(m)));
  RenderParams pre = phantomParams(ph, RenderMode::Dvr);
  pre.preintegrated = true;
  expectStereo(FrameKind::Thin, cam, ipd, pre, "dome_thin_preintegrated");
}

TEST_F(StereoBrickingTest, ClassicalStereoOfBrickedVolumeWithSkippingEqualsUnsplitSingleViews) {
  const Phantom& ph = cachedPhantom("scroll");
  const Shell shell = phantomShell(ph);
  load(ph, shell);
  const Camera cam = classicalTestCamera(ph.volume);
  const double ipd = 0.05 * glm::length(cam.eye - cam.target);
  expectStereo(FrameKind::Classical, cam, ipd, phantomParams(ph, RenderMode::Dvr),
               "scroll_classical_dvr");
  RenderParams p = phantomParams(ph, RenderMode::Mip);
  p.drawSurface = false;
  expectStereo(FrameKind::Classical, cam, ipd, p, "scroll_classical_mip_volume");
}

// The marching options are frame inputs: a frame differing only in them is
// rendered again, the same one reused.
TEST_F(StereoBrickingTest, MarchingOptionsAreFrameInputs) {
  const Phantom& ph = cachedPhantom("dome");
  const Shell shell = phantomShell(ph);
  load(ph, shell);
  const Camera cam = thinPerspective(shell, 48, 36);
  Frame f{
      FrameKind::Thin, {cam.shifted(-1.0), cam.shifted(1.0)}, phantomParams(ph, RenderMode::Dvr)};
  ASSERT_TRUE(split_->renderFrame(f).ok());
  auto again = split_->renderFrame(f);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->reused);
  auto rendered = [&](const char* what) {
    const std::uint64_t n = split_->rendersIssued();
    auto st = split_->renderFrame(f);
    ASSERT_TRUE(st.ok());
    EXPECT_FALSE(st->reused) << what;
    EXPECT_EQ(split_->rendersIssued(), n + 1) << what;
  };
  f.params.emptySpaceSkipping = false;
  rendered("skipping off");
  f.params.preintegrated = true;
  rendered("pre-integration on");
  f.params.constantThickness = true;
  rendered("constant thickness on");
}

}  // namespace
}  // namespace thinvol::gpu
