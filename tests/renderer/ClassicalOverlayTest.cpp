// The classical view's M_curv overlays on the GPU against the CPU
// reference: the per-vertex overlay colours (selections) and the wireframe
// (RenderParams::wireframe), both on the surface behind a faint volume.
// The wire pixels are where the CPU puts them. Validation is on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "RendererTestUtil.hpp"
#include "TestPhantoms.hpp"
#include "renderer/Renderer.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::gpu {
namespace {

constexpr double kMaxRmse = 0.1;  // 8-bit units: the classical promise (measured <= 0.026)
constexpr double kMaxOutlierFraction = 0.01;  // pixels off by more than 8/255

double outlierFraction(const ImageRGBA& a, const ImageRGBA& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const glm::vec4 e = glm::abs(a.pixels[i] - b.pixels[i]);
    if (std::max({e.r, e.g, e.b, e.a}) > 8.0f / 255.0f) ++n;
  }
  return double(n) / double(a.pixels.size());
}

// Pixels where two images differ (by more than 2/255).
std::vector<bool> changed(const ImageRGBA& a, const ImageRGBA& b) {
  std::vector<bool> m(a.pixels.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    const glm::vec4 e = glm::abs(a.pixels[i] - b.pixels[i]);
    m[i] = std::max({e.r, e.g, e.b}) > 2.0f / 255.0f;
  }
  return m;
}

class ClassicalOverlayTest : public test::ValidatedRendererTest {
 protected:
  void SetUp() override {
    ValidatedRendererTest::SetUp();
    if (!renderer_) return;
    const Phantom& ph = test::cachedPhantom("dome");
    volume_ = &ph.volume;
    shell_ = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
    camera_ = test::classicalTestCamera(ph.volume);
    camera_.width = 128;
    camera_.height = 96;
    params_.mode = RenderMode::Dvr;
    params_.tfMin = ph.meta.tfMin;
    params_.tfMax = ph.meta.tfMax;
    params_.opacityScale = 0.05;  // a faint volume: M_curv shows through
  }
  std::pair<ImageRGBA, ImageRGBA> render(const RenderParams& p, const std::string& name) {
    EXPECT_TRUE(renderer_->setVolume(*volume_).ok());
    EXPECT_TRUE(renderer_->setShell(shell_).ok());
    ImageRGBA gpu = renderer_->renderClassical(camera_, p).value();
    ImageRGBA cpu = renderClassicalCpu(*volume_, &shell_, camera_, p);
    const ImageDiff d = compareImages(gpu, cpu);
    const double out = outlierFraction(gpu, cpu);
    std::printf("  %-28s rmse %.3f  max %6.2f  >8: %.4f of the pixels (8-bit units)\n",
                name.c_str(), d.rmse, d.maxAbs, out);
    if (d.rmse > kMaxRmse || out > kMaxOutlierFraction) {
      (void)writePng(test::testOutputDir() / (name + "_gpu.png"), gpu);
      (void)writePng(test::testOutputDir() / (name + "_cpu.png"), cpu);
    }
    EXPECT_LE(d.rmse, kMaxRmse) << name;
    EXPECT_LE(out, kMaxOutlierFraction) << name;
    return {std::move(gpu), std::move(cpu)};
  }
  const Volume* volume_ = nullptr;
  Shell shell_;
  Camera camera_;
  RenderParams params_;
};

TEST_F(ClassicalOverlayTest, SelectionOverlayMatchesCpu) {
  const auto [plainGpu, plainCpu] = render(params_, "dome_context_plain");
  // A selection: opaque red on a third of the vertices, a half-transparent
  // blue on another third (premultiplied).
  shell_.overlay.assign(shell_.vertexCount(), glm::vec4(0.0f));
  const std::size_t n = shell_.vertexCount();
  for (std::size_t v = 0; v < n / 3; ++v) shell_.overlay[v] = glm::vec4(1.0f, 0.0f, 0.0f, 1.0f);
  for (std::size_t v = n / 3; v < 2 * n / 3; ++v)
    shell_.overlay[v] = glm::vec4(0.0f, 0.0f, 0.5f, 0.5f);
  const auto [gpu, cpu] = render(params_, "dome_context_selection");
  int red = 0;
  for (const glm::vec4& c : gpu.pixels)
    if (c.r > c.g + 0.3f && c.r > c.b + 0.3f) ++red;
  EXPECT_GT(red, int(0.01 * double(gpu.pixels.size()))) << "the selection shows on M_curv";
  EXPECT_GT(compareImages(gpu, plainGpu).rmse, 5.0);
}

TEST_F(ClassicalOverlayTest, WireframeMatchesCpuWhereTheEdgesAre) {
  RenderParams p = params_;
  p.wireframe = true;
  const auto [plainGpu, plainCpu] = render(params_, "dome_context_nowire");
  const auto [gpu, cpu] = render(p, "dome_context_wireframe");
  // The wire pixels: where the wireframe changed the image, on each side.
  const std::vector<bool> g = changed(gpu, plainGpu), c = changed(cpu, plainCpu);
  int both = 0, either = 0, wires = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    both += g[i] && c[i];
    either += g[i] || c[i];
    wires += c[i];
  }
  const double iou = either ? double(both) / double(either) : 0.0;
  std::printf("  wire pixels: %d (CPU), IoU GPU vs CPU %.3f\n", wires, iou);
  EXPECT_GT(wires, int(0.02 * double(g.size()))) << "edges are drawn";
  EXPECT_GE(iou, 0.9);
  // Wireframe also in a stereo frame, multiview == one view at a time.
  const Frame f{FrameKind::Classical, {camera_.shifted(-2.0), camera_.shifted(2.0)}, p};
  auto views = renderer_->renderViews(f).value();
  const ImageRGBA right = renderer_->renderClassical(f.views[1], p).value();
  EXPECT_LE(compareImages(views[1], right).rmse, 1.0);
}

}  // namespace
}  // namespace thinvol::gpu
