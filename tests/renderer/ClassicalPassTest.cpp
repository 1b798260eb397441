// The GPU classical pass (`--context`) against the double-precision CPU
// reference renderClassicalCpu: every mode × every phantom in the golden
// image test's ClassicalView camera, with and without M_curv, with a crop
// box. The CPU ends a ray at the exact BVH hit of M_curv, the GPU at the
// rasterised hit (float), so a tiny fraction of pixels on silhouettes may
// differ; RMSE and the share of outliers are bounded. Validation is on and
// any message fails the test. Without a Vulkan device the tests skip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "RendererTestUtil.hpp"
#include "TestPhantoms.hpp"
#include "renderer/Renderer.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::gpu {
namespace {

// Bounds in 8-bit units, outliers: off by > 8 / 255. The README promises
// RMSE < 0.1/255 for the classical view; lavapipe measures <= 0.073 (the
// scroll), so a regression past the promise fails.
constexpr double kMaxRmse = 0.1;
constexpr double kMaxOutlierFraction = 0.01;

Camera classicalCamera(const Volume& v) {
  return test::classicalTestCamera(v);
}

struct Variant {
  const char* name;
  bool surface;
  bool crop;
};

class ClassicalPassTest : public test::ValidatedRendererTest {
 protected:
  void expectMatch(const Volume& volume, const Shell& shell, const Camera& camera,
                   const RenderParams& params, const std::string& name) {
    GpuRenderStats stats;
    auto gpu = renderer_->renderClassical(camera, params, &stats);
    ASSERT_TRUE(gpu.ok()) << gpu.error().message();
    CpuRenderStats cs;
    ImageRGBA cpu = renderClassicalCpu(volume, &shell, camera, params, {}, &cs);
    ImageDiff d = compareImages(*gpu, cpu);
    int outliers = 0;
    for (std::size_t i = 0; i < cpu.pixels.size(); ++i) {
      glm::vec4 e = glm::abs(gpu->pixels[i] - cpu.pixels[i]);
      if (std::max({e.r, e.g, e.b, e.a}) > 8.0f / 255.0f) ++outliers;
    }
    const double fraction = double(outliers) / double(cpu.pixels.size());
    // Guard against comparing two empty pictures.
    const auto covered = std::count_if(cpu.pixels.begin(), cpu.pixels.end(),
                                       [](const glm::vec4& c) { return c.a > 0.0f; });
    EXPECT_GT(double(covered), 0.01 * double(cpu.pixels.size())) << name << ": nothing drawn";
    std::printf("  %-32s rmse %.3f  max %6.2f  >8: %3d of %d px  (8-bit units; gpu %.2f ms)\n",
                name.c_str(), d.rmse, d.maxAbs, outliers, int(cpu.pixels.size()), stats.gpuMs);
    RecordProperty(name + "_rmse", std::to_string(d.rmse));
    if (d.rmse > kMaxRmse || fraction > kMaxOutlierFraction) {
      ImageRGBA diff(cpu.width, cpu.height);
      for (std::size_t i = 0; i < diff.pixels.size(); ++i) {
        float e = glm::length(gpu->pixels[i] - cpu.pixels[i]);
        diff.pixels[i] = glm::vec4(std::min(1.0f, 16.0f * e), 0, 0, 1);
      }
      const auto dir = test::testOutputDir();
      (void)writePng(dir / (name + "_gpu.png"), *gpu);
      (void)writePng(dir / (name + "_cpu.png"), cpu);
      (void)writePng(dir / (name + "_diff.png"), diff);
    }
    EXPECT_LE(d.rmse, kMaxRmse) << name << ": max abs " << d.maxAbs;
    EXPECT_LE(fraction, kMaxOutlierFraction) << name;
  }
};

class ClassicalPassPhantomTest : public ClassicalPassTest,
                                 public ::testing::WithParamInterface<std::string> {};

TEST_P(ClassicalPassPhantomTest, MatchesCpuReferenceInEveryMode) {
  const Phantom& ph = test::cachedPhantom(GetParam());
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  const Camera cam = classicalCamera(ph.volume);
  // The crop cuts a quarter off x, a fifth off y and the top third off z,
  // through M_curv and the volume alike.
  glm::dvec3 a = ph.volume.indexToPhysical(glm::dvec3(0.0));
  glm::dvec3 b = ph.volume.indexToPhysical(glm::dvec3(ph.volume.dims() - glm::ivec3(1)));
  const glm::dvec3 ext = glm::abs(b - a);
  Box crop{glm::min(a, b) + glm::dvec3(0.25, 0.0, 0.0) * ext,
           glm::max(a, b) - glm::dvec3(0.0, 0.2, 0.33) * ext};
  const Variant variants[] = {
      {"surface", true, false}, {"volume", false, false}, {"surface_crop", true, true}};
  for (RenderMode m :
       {RenderMode::Dvr, RenderMode::Iso, RenderMode::IsoDistance, RenderMode::Mip}) {
    for (const Variant& v : variants) {
      RenderParams p;
      p.mode = m;
      p.tfMin = ph.meta.tfMin;
      p.tfMax = ph.meta.tfMax;
      p.iso = ph.meta.iso;
      p.drawSurface = v.surface;
      if (v.crop) p.crop = crop;
      expectMatch(ph.volume, shell, cam, p,
                  GetParam() + "_context_" + std::string(toString(m)) + "_" + v.name);
    }
  }
}

// An orthographic camera (the --fit kind of ray: parallel, from the eye
// plane), and the thin view rendered in between does not disturb the pass.
TEST_F(ClassicalPassTest, OrthographicViewMatchesCpuReference) {
  const Phantom& ph = test::cachedPhantom("dome");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  Camera cam = classicalCamera(ph.volume);
  const double extent = glm::length(cam.eye - cam.target) * 0.45;
  cam.kind = Camera::Kind::Orthographic;
  cam.orthoWidth = extent * double(cam.width) / double(cam.height);
  cam.orthoHeight = extent;
  RenderParams p;
  p.tfMin = ph.meta.tfMin;
  p.tfMax = ph.meta.tfMax;
  p.iso = ph.meta.iso;
  for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso}) {
    p.mode = m;
    expectMatch(ph.volume, shell, cam, p, "dome_context_ortho_" + std::string(toString(m)));
    ASSERT_TRUE(renderer_->renderThin(cam, p).ok());
  }
}

INSTANTIATE_TEST_SUITE_P(Phantoms, ClassicalPassPhantomTest,
                         ::testing::Values("scroll", "papyrus", "dome", "battery"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace thinvol::gpu
