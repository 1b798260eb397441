// The GPU thin pass against the double-precision CPU reference (the oracle):
// every mode × every phantom in the --fit view, a perspective view, the other
// voxel types, partial uploads; the validation layer is on and any message
// it reports fails the test. Without a Vulkan device the tests skip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "RendererTestUtil.hpp"
#include "TestPhantoms.hpp"
#include "renderer/Renderer.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::gpu {
namespace {

namespace fs = std::filesystem;

// Bounds in 8-bit units. The README promises RMSE < 0.01/255 for the thin
// view; lavapipe gives <= 0.003 with max abs <= 0.13, so a regression past
// the promise fails. A max-abs bound would be fragile on other drivers (one
// iso hit flipping by an ulp is 255), so the tail is bounded as a fraction
// of pixels off by more than 8.
constexpr double kMaxRmse = 0.01;
constexpr double kMaxOutlierFraction = 0.005;

struct Comparison {
  double rmse = 1e9, maxAbs = 1e9;
  double outlierFraction = 1.0;  // pixels off by more than 8/255 in some channel
};

using test::cachedPhantom;
fs::path outputDir() {
  return test::testOutputDir();
}

class ThinPassTest : public test::ValidatedRendererTest {
 protected:
  // GPU vs CPU for one view; writes both and a diff on failure.
  Comparison compare(const Volume& volume, const Shell& shell, const Camera& camera,
                     const RenderParams& params, const std::string& name) {
    EXPECT_TRUE(renderer_->setVolume(volume).ok());
    EXPECT_TRUE(renderer_->setShell(shell).ok());
    GpuRenderStats stats;
    auto gpu = renderer_->renderThin(camera, params, &stats);
    EXPECT_TRUE(gpu.ok()) << (gpu.ok() ? "" : gpu.error().message());
    if (!gpu.ok()) return {};
    CpuRenderStats cs;
    ImageRGBA cpu = renderThinCpu(volume, shell, camera, params, {}, &cs);
    ImageDiff d = compareImages(*gpu, cpu);
    // Pixels off by more than 8/255 in some channel: isolated sampling flips.
    int outliers = 0;
    for (std::size_t i = 0; i < cpu.pixels.size(); ++i) {
      glm::vec4 e = glm::abs(gpu->pixels[i] - cpu.pixels[i]);
      if (std::max({e.r, e.g, e.b, e.a}) > 8.0f / 255.0f) {
        if (outliers < 3 && std::getenv("THINVOL_TEST_VERBOSE"))
          std::printf("    (%d,%d) gpu %.3f %.3f cpu %.3f %.3f\n", int(i % cpu.width),
                      int(i / cpu.width), gpu->pixels[i].r, gpu->pixels[i].a, cpu.pixels[i].r,
                      cpu.pixels[i].a);
        ++outliers;
      }
    }
    std::printf("  %-24s rmse %.3f  max %6.2f  >8: %4d of %d px  (8-bit units; gpu %.2f ms)\n",
                name.c_str(), d.rmse, d.maxAbs, outliers, int(cpu.pixels.size()), stats.gpuMs);
    ::testing::Test::RecordProperty(name + "_rmse", std::to_string(d.rmse));
    ::testing::Test::RecordProperty(name + "_max", std::to_string(d.maxAbs));
    if (d.rmse > kMaxRmse || outliers > kMaxOutlierFraction * double(cpu.pixels.size())) {
      ImageRGBA diff(cpu.width, cpu.height);
      for (std::size_t i = 0; i < diff.pixels.size(); ++i) {
        float e = glm::length(gpu->pixels[i] - cpu.pixels[i]);
        diff.pixels[i] = glm::vec4(std::min(1.0f, 16.0f * e), 0, 0, 1);
      }
      (void)writePng(outputDir() / (name + "_gpu.png"), *gpu);
      (void)writePng(outputDir() / (name + "_cpu.png"), cpu);
      (void)writePng(outputDir() / (name + "_diff.png"), diff);
    }
    return {d.rmse, d.maxAbs, double(outliers) / double(cpu.pixels.size())};
  }

  static RenderParams phantomParams(const Phantom& ph, RenderMode m) {
    RenderParams p;
    p.mode = m;
    p.tfMin = ph.meta.tfMin;
    p.tfMax = ph.meta.tfMax;
    p.iso = ph.meta.iso;
    return p;
  }
  static Camera fitCamera(const Shell& shell, int width) {
    glm::dvec3 lo, hi;
    shell.flatBounds(lo, hi);
    return Camera::fit(lo, hi, width, Camera::fitHeight(lo, hi, width));
  }
};

TEST_F(ThinPassTest, ValidationLayerIsOn) {
  EXPECT_TRUE(renderer_->instance().validationEnabled())
      << "VK_LAYER_KHRONOS_validation is not installed";
  std::printf("  device: %s\n", renderer_->deviceName().c_str());
}

class ThinPassPhantomTest : public ThinPassTest,
                            public ::testing::WithParamInterface<std::string> {};

TEST_P(ThinPassPhantomTest, FitViewMatchesCpuReferenceInEveryMode) {
  const Phantom& ph = cachedPhantom(GetParam());
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  Camera cam = fitCamera(shell, 128);
  for (RenderMode m :
       {RenderMode::Dvr, RenderMode::Iso, RenderMode::IsoDistance, RenderMode::Mip}) {
    std::string name = GetParam() + "_" + std::string(toString(m));
    Comparison d = compare(ph.volume, shell, cam, phantomParams(ph, m), name);
    EXPECT_LE(d.rmse, kMaxRmse) << name << ": max abs " << d.maxAbs;
    EXPECT_LE(d.outlierFraction, kMaxOutlierFraction) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(Phantoms, ThinPassPhantomTest,
                         ::testing::Values("scroll", "papyrus", "dome", "battery"),
                         [](const auto& info) { return info.param; });

TEST_F(ThinPassTest, PerspectiveViewMatchesCpuReference) {
  const Phantom& ph = cachedPhantom("dome");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  Camera cam;
  cam.kind = Camera::Kind::Perspective;
  cam.width = 120;
  cam.height = 90;
  glm::dvec3 c = 0.5 * (lo + hi);
  double extent = std::max(hi.x - lo.x, hi.y - lo.y);
  cam.target = c;
  cam.eye = c + glm::dvec3(0.25 * extent, -0.3 * extent, 1.2 * extent);
  cam.fovYDegrees = 45.0;
  for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso}) {
    std::string name = "dome_perspective_" + std::string(toString(m));
    Comparison d = compare(ph.volume, shell, cam, phantomParams(ph, m), name);
    EXPECT_LE(d.rmse, kMaxRmse) << name << ": max abs " << d.maxAbs;
    EXPECT_LE(d.outlierFraction, kMaxOutlierFraction) << name;
  }
}

// The same scroll stored as uint16, int16 and float32 (values and windows
// scaled alike) renders like the CPU reference of that volume.
TEST_F(ThinPassTest, VertexOverlayMatchesCpuReference) {
  // The per-vertex overlay (distortion, crossing, selection maps) is
  // composited over the thin view identically on both renderers.
  const Phantom& ph = cachedPhantom("dome");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  shell.overlay.resize(shell.vertexCount());
  for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
    float a = float(v % 7) / 10.0f;  // varying opacity, premultiplied colour
    shell.overlay[v] = glm::vec4(a * 0.9f, a * 0.2f * float(v % 3), a * 0.5f, a);
  }
  Comparison c = compare(ph.volume, shell, fitCamera(shell, 96), phantomParams(ph, RenderMode::Dvr),
                         "dome_overlay");
  EXPECT_LE(c.rmse, kMaxRmse);
  EXPECT_LE(c.outlierFraction, kMaxOutlierFraction);
}

TEST_F(ThinPassTest, EveryVoxelTypeMatchesCpuReference) {
  const Phantom& ph = cachedPhantom("scroll");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  Camera cam = fitCamera(shell, 96);
  struct Case {
    VoxelType type;
    double scale, offset;
  };
  for (Case k : {Case{VoxelType::U16, 257.0, 0.0}, Case{VoxelType::I16, 100.0, -12000.0},
                 Case{VoxelType::F32, 1.0 / 255.0, 0.0}}) {
    const Volume v = test::retypedVolume(ph.volume, k.type, [&](int, int, int, double value) {
      return value * k.scale + k.offset;
    });
    for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso}) {
      RenderParams p = phantomParams(ph, m);
      p.tfMin = p.tfMin * k.scale + k.offset;
      p.tfMax = p.tfMax * k.scale + k.offset;
      p.iso = p.iso * k.scale + k.offset;
      std::string name = "scroll_" + std::string(toString(k.type)) + "_" + std::string(toString(m));
      Comparison diff = compare(v, shell, cam, p, name);
      EXPECT_LE(diff.rmse, kMaxRmse) << name << ": max abs " << diff.maxAbs;
      EXPECT_LE(diff.outlierFraction, kMaxOutlierFraction) << name;
    }
  }
}

// Editing front/back of a range of vertices and uploading only that range
// gives the image of a full re-upload.
TEST_F(ThinPassTest, PartialUploadEqualsFullUpload) {
  const Phantom& ph = cachedPhantom("papyrus");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  Camera cam = fitCamera(shell, 96);
  RenderParams p = phantomParams(ph, RenderMode::Dvr);
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  const std::uint32_t n = std::uint32_t(shell.vertexCount());
  const std::uint32_t first = n / 4, count = n / 3;
  for (std::uint32_t i = first; i < first + count; ++i) {
    shell.front[i] *= 2.0;
    shell.back[i] *= 0.5;
  }
  ASSERT_TRUE(renderer_->updateShellVertices(shell, first, count).ok());
  ImageRGBA partial = renderer_->renderThin(cam, p).value();
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  ImageRGBA full = renderer_->renderThin(cam, p).value();
  ImageDiff d = compareImages(partial, full);
  EXPECT_EQ(d.maxAbs, 0.0);
}

// Sub-allocations share blocks, freed ranges coalesce and are reused, big
// requests get a dedicated block that goes with them.
TEST_F(ThinPassTest, MemoryAllocatorSubAllocatesAndCoalesces) {
  const VkDeviceSize block = VkDeviceSize(1) << 20;
  MemoryAllocator alloc(renderer_->device(), block);
  {
    std::vector<Buffer> small;
    for (int i = 0; i < 8; ++i)
      small.push_back(Buffer::create(renderer_->device(), alloc, 100 * 1024,
                                     VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::Upload,
                                     "test buffer " + std::to_string(i))
                          .value());
    EXPECT_EQ(alloc.stats().blocks, 1u);
    EXPECT_GE(alloc.stats().used, 8u * 100 * 1024);
    small.erase(small.begin() + 2, small.begin() + 6);  // a hole in the middle
    Buffer big = Buffer::create(renderer_->device(), alloc, 380 * 1024,
                                VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::Upload, "refill")
                     .value();
    EXPECT_EQ(alloc.stats().blocks, 1u) << "the coalesced hole is reused";
    Buffer huge = Buffer::create(renderer_->device(), alloc, block,
                                 VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::Upload, "huge")
                      .value();
    EXPECT_EQ(alloc.stats().blocks, 2u);
  }
  EXPECT_EQ(alloc.stats().blocks, 1u) << "the dedicated block is released";
  EXPECT_EQ(alloc.stats().used, 0u);
}

// An orthographic eye between M_flat's halves, looking along -z with the
// half at larger x raised above it: only what lies in front of the eye's
// plane is drawn, as on the CPU (whose rays start on that plane; the GPU
// drew M_flat behind an orthographic eye).
TEST_F(ThinPassTest, OrthographicEyeClipsWhatIsBehindIt) {
  const Phantom& ph = cachedPhantom("dome");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  const RenderParams p = phantomParams(ph, RenderMode::Dvr);
  Camera front = fitCamera(shell, 64);
  Camera behind = front;
  behind.eye.z = -5.0;  // M_flat (z = 0) lies behind this eye
  behind.target = behind.eye + glm::dvec3(0.0, 0.0, -1.0);
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  auto coverage = [](const ImageRGBA& img) {
    std::size_t n = 0;
    for (const auto& px : img.pixels) n += px.a > 0.0f;
    return double(n) / double(img.pixels.size());
  };
  for (bool inFront : {true, false}) {
    const Camera& cam = inFront ? front : behind;
    auto gpu = renderer_->renderThin(cam, p);
    ASSERT_TRUE(gpu.ok());
    const ImageRGBA cpu = renderThinCpu(ph.volume, shell, cam, p, {});
    EXPECT_LE(compareImages(*gpu, cpu).rmse, kMaxRmse);
    EXPECT_EQ(coverage(*gpu) > 0.05, inFront) << "eye z " << cam.eye.z;
    EXPECT_EQ(coverage(cpu) > 0.05, inFront) << "eye z " << cam.eye.z;
  }
}

// A volume beyond the image limit is split into texture pieces: see
// BrickingTest.cpp.

}  // namespace
}  // namespace thinvol::gpu
