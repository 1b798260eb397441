// The signed slab offset (spec §2: t in [offset - front, offset + back]):
// at normal incidence a constant offset d equals the lengths shifted by it
// (front - d, back + d), on the CPU and the GPU; a per-vertex offset that
// varies, negative and positive, renders on the GPU as on the CPU in every
// mode, with and without constant thickness.
#include <gtest/gtest.h>

#include <string>

#include "MarchTestUtil.hpp"
#include "RendererTestUtil.hpp"
#include "renderer/Renderer.hpp"
#include "scene/CpuRenderer.hpp"

namespace thinvol::gpu {
namespace {

using namespace thinvol::test;

constexpr double kMaxRmse = 0.05;  // 8-bit units

class OffsetTest : public ValidatedRendererTest {
 protected:
  ImageRGBA gpu(const Shell& shell, const Camera& cam, const RenderParams& p) {
    EXPECT_TRUE(renderer_->setShell(shell).ok());
    auto img = renderer_->renderThin(cam, p);
    EXPECT_TRUE(img.ok());
    return img.ok() ? std::move(*img) : ImageRGBA();
  }
};

TEST_F(OffsetTest, ConstantOffsetEqualsShiftedLengths) {
  const Phantom& ph = cachedPhantom("papyrus");
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  const double f = 3.0 * ph.volume.minSpacing(), b = 1.0 * ph.volume.minSpacing();
  const double d = 1.5 * ph.volume.minSpacing();
  Shell offset = Shell::build(ph.mesh, f, b);
  offset.offset.assign(offset.vertexCount(), d);
  const Shell shifted = Shell::build(ph.mesh, f - d, b + d);
  const Shell plain = Shell::build(ph.mesh, f, b);
  const Camera cam = fitCamera(plain, 80);
  for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso, RenderMode::Mip}) {
    const RenderParams p = phantomParams(ph, m);
    const std::string name(toString(m));
    const ImageRGBA a = renderThinCpu(ph.volume, offset, cam, p, {});
    const ImageRGBA s = renderThinCpu(ph.volume, shifted, cam, p, {});
    const ImageRGBA z = renderThinCpu(ph.volume, plain, cam, p, {});
    EXPECT_LE(compareImages(a, s).rmse, 1e-3) << name << ": cpu, offset vs shifted lengths";
    EXPECT_GT(compareImages(a, z).rmse, 0.5) << name << ": the offset changed nothing";
    EXPECT_LE(compareImages(gpu(offset, cam, p), a).rmse, kMaxRmse) << name << ": gpu vs cpu";
    EXPECT_LE(compareImages(gpu(shifted, cam, p), s).rmse, kMaxRmse) << name;
  }
}

TEST_F(OffsetTest, VaryingSignedOffsetMatchesCpuReference) {
  const Phantom& ph = cachedPhantom("scroll");
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  Shell shell = phantomShell(ph);
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
    const double u = (shell.mesh.flat[v].x - lo.x) / (hi.x - lo.x);  // 0..1 across M_flat
    shell.offset[v] = (2.0 * u - 1.0) * 2.0 * ph.volume.minSpacing();
  }
  const Camera fit = fitCamera(shell, 80), oblique = obliqueCamera(shell, 64, 48);
  for (RenderMode m : kAllModes)
    for (bool thick : {false, true}) {
      RenderParams p = phantomParams(ph, m);
      p.constantThickness = thick;
      for (const Camera* cam : {&fit, &oblique}) {
        const std::string name = std::string(toString(m)) + (thick ? " constant thickness" : "") +
                                 (cam == &fit ? " fit" : " oblique");
        const ImageRGBA cpu = renderThinCpu(ph.volume, shell, *cam, p, {});
        const ImageDiff d = compareImages(gpu(shell, *cam, p), cpu);
        std::printf("  offset %-34s gpu vs cpu: rmse %.3f  max %.2f\n", name.c_str(), d.rmse,
                    d.maxAbs);
        EXPECT_LE(d.rmse, kMaxRmse) << name;
        EXPECT_GT(coverage(cpu), 0.05) << name;
      }
    }
}

}  // namespace
}  // namespace thinvol::gpu
