// Pre-integrated dvr and constant thickness on the GPU against the CPU
// reference (RMSE <= 0.1/255, the max abs error printed and bounded as a
// share of outlier pixels), every phantom; constant thickness at normal
// incidence (the --fit view) equals the default image, and off the normal
// it changes the picture.
#include <gtest/gtest.h>

#include "MarchTestUtil.hpp"
#include "RendererTestUtil.hpp"
#include "renderer/Renderer.hpp"
#include "scene/CpuRenderer.hpp"

namespace thinvol::gpu {
namespace {

using namespace thinvol::test;

// 8-bit units: the classical view's promise, < 0.1/255 (measured <= 0.073
// classical, <= 0.005 thin).
constexpr double kMaxRmse = 0.1;
constexpr double kMaxOutlierFraction = 0.01;  // pixels off by more than 8/255

class MarchOptionsTest : public ValidatedRendererTest {
 protected:
  void setScene(const Phantom& ph, const Shell& shell) {
    ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
    ASSERT_TRUE(renderer_->setShell(shell).ok());
  }
  // GPU vs CPU of one view; returns the GPU image.
  ImageRGBA expectMatch(const Phantom& ph, const Shell& shell, const Camera& cam,
                        const RenderParams& p, bool thin, const std::string& name) {
    auto gpu = thin ? renderer_->renderThin(cam, p) : renderer_->renderClassical(cam, p);
    EXPECT_TRUE(gpu.ok()) << name;
    if (!gpu.ok()) return {};
    ImageRGBA cpu = thin ? renderThinCpu(ph.volume, shell, cam, p, {})
                         : renderClassicalCpu(ph.volume, &shell, cam, p, {});
    ImageDiff d = compareImages(*gpu, cpu);
    int outliers = 0;
    for (std::size_t i = 0; i < cpu.pixels.size(); ++i) {
      glm::vec4 e = glm::abs(gpu->pixels[i] - cpu.pixels[i]);
      if (std::max({e.r, e.g, e.b, e.a}) > 8.0f / 255.0f) ++outliers;
    }
    const double fraction = double(outliers) / double(cpu.pixels.size());
    std::printf("  %-36s gpu vs cpu: rmse %.3f  max %6.2f  >8: %d px (8-bit units)\n", name.c_str(),
                d.rmse, d.maxAbs, outliers);
    RecordProperty(name + "_rmse", std::to_string(d.rmse));
    EXPECT_LE(d.rmse, kMaxRmse) << name << ": max abs " << d.maxAbs;
    EXPECT_LE(fraction, kMaxOutlierFraction) << name << ": max abs " << d.maxAbs;
    EXPECT_GT(coverage(cpu), 0.01) << name << ": nothing drawn";
    return std::move(*gpu);
  }
};

class MarchOptionsPhantomTest : public MarchOptionsTest,
                                public ::testing::WithParamInterface<std::string> {};

TEST_P(MarchOptionsPhantomTest, PreintegratedDvrMatchesCpuReference) {
  const Phantom& ph = cachedPhantom(GetParam());
  Shell shell = phantomShell(ph);
  setScene(ph, shell);
  RenderParams p = phantomParams(ph, RenderMode::Dvr);
  p.preintegrated = true;
  expectMatch(ph, shell, fitCamera(shell, 96), p, true, GetParam() + "_preintegrated_fit");
  expectMatch(ph, shell, classicalTestCamera(ph.volume), p, false,
              GetParam() + "_preintegrated_context");
  p.stepVoxels = 2.0;  // a coarse step: the table and the step correction at work
  expectMatch(ph, shell, fitCamera(shell, 96), p, true, GetParam() + "_preintegrated_step2_fit");
}

TEST_P(MarchOptionsPhantomTest, ConstantThicknessMatchesCpuReference) {
  const Phantom& ph = cachedPhantom(GetParam());
  Shell shell = phantomShell(ph);
  setScene(ph, shell);
  const Camera oblique = obliqueCamera(shell, 64, 48);
  for (RenderMode m : {RenderMode::Dvr, RenderMode::IsoDistance}) {
    RenderParams p = phantomParams(ph, m);
    p.constantThickness = true;
    const std::string name = GetParam() + "_constant_thickness_" + std::string(toString(m));
    ImageRGBA on = expectMatch(ph, shell, oblique, p, true, name + "_oblique");
    // At normal incidence (--fit: r̄ = -z = -n̄) the scale is 1.
    const Camera fit = fitCamera(shell, 80);
    auto a = renderer_->renderThin(fit, p);
    p.constantThickness = false;
    auto b = renderer_->renderThin(fit, p);
    ASSERT_TRUE(a.ok() && b.ok());
    // Equal up to float noise: a scale of 1 +- 1 ulp may move an iso
    // refinement by that much.
    EXPECT_LE(maxChannelDiff(*a, *b), 1e-3) << name << ": normal incidence";
    EXPECT_LE(compareImages(*a, *b).rmse, 0.01) << name << ": normal incidence";
    ImageRGBA cpuA = renderThinCpu(ph.volume, shell, fit, p, {});
    p.constantThickness = true;
    ImageRGBA cpuB = renderThinCpu(ph.volume, shell, fit, p, {});
    EXPECT_LE(maxChannelDiff(cpuA, cpuB), 1e-6) << name << ": normal incidence (cpu)";
    if (GetParam() == "dome" || GetParam() == "scroll") {
      // Off the normal the segments grow: the picture changes.
      p.constantThickness = false;
      auto off = renderer_->renderThin(oblique, p);
      ASSERT_TRUE(off.ok());
      EXPECT_GT(compareImages(on, *off).rmse, 0.5) << name << ": no effect off the normal";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Phantoms, MarchOptionsPhantomTest,
                         ::testing::Values("scroll", "papyrus", "dome", "battery"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace thinvol::gpu
