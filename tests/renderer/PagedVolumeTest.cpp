// The paged volume (Renderer::setPagedVolume, uploadBricks): with the
// shell's residency set resident the thin view equals the whole-volume
// render bit for bit and the CPU reference within the suite's bounds
// (dvr, mip, iso, iso-distance on scroll and dome), and the classical view
// with every brick equals the whole-volume one; a pool far smaller than
// the set draws the coarse level where fine bricks are missing (pixels
// away from the fine bricks equal the coarse-only render, evicted bricks
// fall back the same way) and converges to the full image over frames
// within the upload budget; uniform bricks take no slot; skipping skips
// and changes nothing; a multiview stereo frame equals two single views.
#include <gtest/gtest.h>

#include <cstdio>

#include "MarchTestUtil.hpp"
#include "PagedTestUtil.hpp"
#include "RendererTestUtil.hpp"
#include "renderer/Renderer.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/Residency.hpp"

namespace thinvol::gpu {
namespace {

using namespace thinvol::test;

constexpr int kBrick = 16;
constexpr int kLevels = 3;
constexpr VkDeviceSize kLots = VkDeviceSize(1) << 30;
constexpr VkDeviceSize kPool = VkDeviceSize(48) << 20;  // holds every phantom brick

class PagedVolumeTest : public ValidatedRendererTest {
 protected:
  struct Paged {
    std::unique_ptr<PyramidSource> source;
    std::vector<BuiltBrick> coarse;  // every brick of the coarsest level
    std::vector<BuiltBrick> fine;    // level 0's shell set
  };

  Paged build(const Phantom& ph, const Shell& shell) {
    Paged p;
    p.source = std::make_unique<PyramidSource>(ph.volume, kLevels);
    BrickBuilder builder(*p.source, kBrick);
    p.coarse = builder.buildLevel(kLevels - 1).value();
    ResidencyParams rp;
    rp.gradients = true;  // every mode's set
    BrickSet set = shellBricks(shell, rp, p.source->level(0), kBrick);
    p.fine = builder.build(0, set).value();
    return p;
  }

  void setPaged(const Paged& p, const Shell& shell, VkDeviceSize pool,
                VkDeviceSize budget) {
    ASSERT_TRUE(
        renderer_->setPagedVolume(pagedDesc(*p.source, kBrick, pool, budget)).ok());
    ASSERT_TRUE(renderer_->setShell(shell).ok());
  }

  static VkDeviceSize slotBytes() { return VkDeviceSize(kBrick + 2) * (kBrick + 2) * (kBrick + 2); }
  static std::size_t nonUniform(const std::vector<BuiltBrick>& b) {
    return std::size_t(
        std::count_if(b.begin(), b.end(), [](const BuiltBrick& x) { return !x.uniform; }));
  }

  ImageRGBA thin(const Camera& cam, const RenderParams& p, GpuRenderStats* st = nullptr) {
    auto img = renderer_->renderThin(cam, p, st);
    EXPECT_TRUE(img.ok()) << (img.ok() ? "" : img.error().message());
    return img.ok() ? std::move(*img) : ImageRGBA();
  }
};

// Pixels that may see a fine brick of `bricks`: near (in the flat image) a
// vertex whose curved point lies within the sampling reach (+ one face) of
// a brick's sample box.
std::vector<bool> footprint(const Phantom& ph, const Shell& shell, const Camera& cam,
                            const std::vector<BuiltBrick>& bricks) {
  const Volume& v = ph.volume;
  const MeshPair& m = ph.mesh;
  double flatEdge = 0.0, curvedEdge = 0.0;
  for (const auto& f : m.faces)
    for (int e = 0; e < 3; ++e) {
      const int a = int(f[e]), b = int(f[(e + 1) % 3]);
      flatEdge = std::max(flatEdge, glm::length(m.flat[a] - m.flat[b]));
      curvedEdge = std::max(curvedEdge, glm::length(m.curved[a] - m.curved[b]));
    }
  const double pixel = (cam.orthoHeight > 0 ? cam.orthoHeight : 1.0) / cam.height;
  const int radius = int(std::ceil(flatEdge / pixel)) + 2;
  const double reach = (std::max(ph.meta.front, ph.meta.back) + curvedEdge) / v.minSpacing() + 2.0;
  std::vector<bool> mask(std::size_t(cam.width) * cam.height, false);
  for (std::size_t i = 0; i < m.curved.size(); ++i) {
    const glm::dvec3 x = v.physicalToIndex(m.curved[i]);
    bool near = false;
    for (const BuiltBrick& b : bricks) {
      const glm::dvec3 lo = glm::dvec3(b.brick * kBrick) - 1.5, hi = lo + double(kBrick) + 2.0;
      const glm::dvec3 d = glm::max(glm::max(lo - x, x - hi), glm::dvec3(0.0));
      near = near || glm::length(d) <= reach;
    }
    if (!near) continue;
    const glm::dvec2 px = cam.project(m.flat[i]);
    for (int y = int(px.y) - radius; y <= int(px.y) + radius; ++y)
      for (int xx = int(px.x) - radius; xx <= int(px.x) + radius; ++xx)
        if (xx >= 0 && y >= 0 && xx < cam.width && y < cam.height)
          mask[std::size_t(y) * cam.width + xx] = true;
  }
  (void)shell;
  return mask;
}

class PagedPhantomTest : public PagedVolumeTest,
                         public ::testing::WithParamInterface<std::string> {};

TEST_P(PagedPhantomTest, ShellSetResidentEqualsWholeVolumeAndCpu) {
  const Phantom& ph = cachedPhantom(GetParam());
  Shell shell = phantomShell(ph);
  const Camera fit = fitCamera(shell, 80);
  const Camera ctx = classicalTestCamera(ph.volume);
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  std::vector<ImageRGBA> whole;
  std::vector<double> wholeMs;
  for (RenderMode m : kAllModes) {
    GpuRenderStats st;
    whole.push_back(thin(fit, phantomParams(ph, m), &st));
    wholeMs.push_back(st.gpuMs);
  }
  RenderParams cp = phantomParams(ph, RenderMode::Dvr);
  ImageRGBA wholeCtx = renderer_->renderClassical(ctx, cp).value();

  Paged p = build(ph, shell);
  setPaged(p, shell, kPool, kLots);
  uploadAll(*renderer_, p.coarse);
  uploadAll(*renderer_, p.fine);
  std::printf("  %s: %zu of %zu fine bricks in the shell set (%zu uniform), %zu coarse\n",
              GetParam().c_str(), p.fine.size(), BrickSet::all(ph.volume.dims(), kBrick).size(),
              p.fine.size() - nonUniform(p.fine), p.coarse.size());
  for (std::size_t i = 0; i < std::size(kAllModes); ++i) {
    const RenderMode m = kAllModes[i];
    const RenderParams params = phantomParams(ph, m);
    GpuRenderStats st;
    ImageRGBA img = thin(fit, params, &st);
    const std::string name = GetParam() + "_" + std::string(toString(m));
    const double d = maxChannelDiff(img, whole[i]);
    ImageRGBA cpu = renderThinCpu(ph.volume, shell, fit, params);
    ImageDiff c = compareImages(img, cpu);
    std::printf(
        "  %-22s paged vs whole max %.2e  vs cpu rmse %.3f max %.2f /255  "
        "(gpu %.2f ms paged, %.2f ms whole; fallback px %llu)\n",
        name.c_str(), d, c.rmse, c.maxAbs, st.gpuMs, wholeMs[i],
        (unsigned long long)st.paged.fallbackPixels);
    EXPECT_EQ(d, 0.0) << name;
    EXPECT_LE(c.rmse, 1.0) << name;
    EXPECT_GT(coverage(img), 0.01) << name;
    EXPECT_EQ(st.paged.fallbackPixels, 0u) << name;
    // Uniform bricks store nothing: one slot per non-uniform brick.
    EXPECT_EQ(st.paged.poolSlotsUsed, nonUniform(p.fine) + nonUniform(p.coarse));
    EXPECT_EQ(st.paged.residentBricks, p.fine.size() + p.coarse.size());
  }

  // The classical view with every level-0 brick resident.
  BrickBuilder builder(*p.source, kBrick);
  uploadAll(*renderer_, builder.buildLevel(0).value());
  GpuRenderStats st;
  ImageRGBA ctxImg = renderer_->renderClassical(ctx, cp, &st).value();
  const double d = maxChannelDiff(ctxImg, wholeCtx);
  std::printf("  %s classical paged vs whole: max %.2e (gpu %.2f ms)\n", GetParam().c_str(), d,
              st.gpuMs);
  EXPECT_LE(d, 1e-6);
  EXPECT_EQ(st.paged.fallbackPixels, 0u);
}

INSTANTIATE_TEST_SUITE_P(Phantoms, PagedPhantomTest, ::testing::Values("scroll", "dome"),
                         [](const auto& info) { return info.param; });

TEST_F(PagedVolumeTest, UniformBricksTakeNoSlotAndSampleAsTheWholeVolume) {
  const Phantom& ph = cachedPhantom("dome");
  // Air (0) in the first third along x and a block of 137 in the last: uniform bricks.
  Volume v = ph.volume;
  const glm::ivec3 d = v.dims();
  for (int k = 0; k < d.z; ++k)
    for (int j = 0; j < d.y; ++j)
      for (int i = 0; i < d.x; ++i)
        if (i < d.x / 3)
          v.setVoxel(i, j, k, 0.0);
        else if (i >= 2 * d.x / 3)
          v.setVoxel(i, j, k, 137.0);
  v.updateStatistics();
  Shell shell = phantomShell(ph);
  const Camera fit = fitCamera(shell, 80);
  ASSERT_TRUE(renderer_->setVolume(v).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  std::vector<ImageRGBA> whole;
  for (RenderMode m : kAllModes) whole.push_back(thin(fit, phantomParams(ph, m)));
  PyramidSource src(v, 2);
  BrickBuilder builder(src, kBrick);
  auto coarse = builder.buildLevel(1).value(), fine = builder.buildLevel(0).value();
  ASSERT_TRUE(renderer_->setPagedVolume(pagedDesc(src, kBrick, kPool, kLots)).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  uploadAll(*renderer_, coarse);
  uploadAll(*renderer_, fine);
  const std::size_t uniform = fine.size() - nonUniform(fine) + coarse.size() - nonUniform(coarse);
  for (std::size_t i = 0; i < std::size(kAllModes); ++i) {
    GpuRenderStats st;
    ImageRGBA img = thin(fit, phantomParams(ph, kAllModes[i]), &st);
    const double diff = maxChannelDiff(img, whole[i]);
    std::printf("  %-12s %zu uniform of %zu bricks; slots %llu; paged vs whole max %.2e\n",
                std::string(toString(kAllModes[i])).c_str(), uniform, fine.size() + coarse.size(),
                (unsigned long long)st.paged.poolSlotsUsed, diff);
    EXPECT_EQ(diff, 0.0);
    EXPECT_GT(uniform, 10u);
    EXPECT_EQ(st.paged.poolSlotsUsed, nonUniform(fine) + nonUniform(coarse));
    EXPECT_EQ(st.paged.residentBricks, fine.size() + coarse.size());
  }
  const PagedVolumeStats ps = renderer_->pagedVolume()->stats();
  EXPECT_EQ(ps.bytesUploaded, (nonUniform(fine) + nonUniform(coarse)) * slotBytes());
}

TEST_F(PagedVolumeTest, SmallPoolFallsBackToCoarseAndConverges) {
  const Phantom& ph = cachedPhantom("scroll");
  Shell shell = phantomShell(ph);
  const Camera fit = fitCamera(shell, 80);
  // A window over the whole range: every sampled voxel is visible, so a
  // pixel the coarse level leaves empty would be a hole, not faint data.
  RenderParams params = phantomParams(ph, RenderMode::Dvr);
  params.tfMin = ph.volume.valueRange().first - 1.0;
  params.tfMax = ph.volume.valueRange().second;
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  ImageRGBA full = thin(fit, params);
  Paged p = build(ph, shell);

  // The coarse level and room for 6 fine bricks.
  const std::size_t extra = 6;
  setPaged(p, shell, (nonUniform(p.coarse) + extra) * slotBytes(), kLots);
  uploadAll(*renderer_, p.coarse);
  GpuRenderStats st;
  ImageRGBA coarse = thin(fit, params, &st);
  EXPECT_GT(st.paged.fallbackPixels, 0u);
  // No holes: where the full render has content, so has the coarse one.
  int content = 0, holes = 0;
  for (std::size_t i = 0; i < full.pixels.size(); ++i)
    if (full.pixels[i].a > 0.02f) {
      ++content;
      holes += coarse.pixels[i].a <= 0.0f ? 1 : 0;
    }
  std::printf("  coarse only: %d content pixels, %d empty; fallback px %llu\n", content, holes,
              (unsigned long long)st.paged.fallbackPixels);
  EXPECT_GT(content, 100);
  EXPECT_EQ(holes, 0);

  // A few non-uniform fine bricks: pixels away from them stay the coarse ones.
  std::vector<BuiltBrick> some;
  for (std::size_t i = p.fine.size() / 2; i < p.fine.size() && some.size() < extra; ++i)
    if (!p.fine[i].uniform) some.push_back(p.fine[i]);
  uploadAll(*renderer_, some);
  ImageRGBA mixed = thin(fit, params, &st);
  std::vector<bool> near = footprint(ph, shell, fit, some);
  int away = 0, changedAway = 0, changedNear = 0;
  for (std::size_t i = 0; i < mixed.pixels.size(); ++i) {
    const bool same = mixed.pixels[i] == coarse.pixels[i];
    if (near[i])
      changedNear += same ? 0 : 1;
    else {
      ++away;
      changedAway += same ? 0 : 1;
    }
  }
  std::printf("  6 fine bricks: %d px away from them (%d changed), %d near changed\n", away,
              changedAway, changedNear);
  EXPECT_GT(away, 100);
  EXPECT_EQ(changedAway, 0);
  EXPECT_GT(changedNear, 0);

  // More fine bricks than slots: the 6 are evicted (LRU), the coarse level stays.
  std::vector<BuiltBrick> others(p.fine.begin(),
                                 p.fine.begin() + std::ptrdiff_t(p.fine.size() / 2));
  auto rest = uploadsOf(others);
  auto up = renderer_->uploadBricks(rest);
  ASSERT_TRUE(up.ok());
  EXPECT_EQ(up->accepted, extra);  // then the pool is full of this call's bricks
  EXPECT_EQ(up->evicted, extra);
  ImageRGBA evicted = thin(fit, params, &st);
  EXPECT_EQ(st.paged.poolSlotsUsed, nonUniform(p.coarse) + extra);
  for (const BuiltBrick& b : p.coarse) {
    EXPECT_TRUE(renderer_->pagedVolume()->resident({b.level, b.brick}));
  }
  holes = 0;
  for (std::size_t i = 0; i < full.pixels.size(); ++i)
    holes += full.pixels[i].a > 0.02f && evicted.pixels[i].a <= 0.0f ? 1 : 0;
  EXPECT_EQ(holes, 0);

  // A pool that holds the set, 8 bricks' bytes a frame: converges to the full image.
  const VkDeviceSize budget = 8 * slotBytes();
  setPaged(p, shell, kPool, budget);
  uploadAll(*renderer_, p.coarse);  // the coarsest level is not held to the budget
  auto pending = uploadsOf(p.fine);
  int frames = 0;
  ImageRGBA last;
  double firstDiff = -1.0;
  while (!pending.empty() && frames < 1000) {
    auto r = renderer_->uploadBricks(pending);
    ASSERT_TRUE(r.ok());
    pending.erase(pending.begin(), pending.begin() + std::ptrdiff_t(r->accepted));
    last = thin(fit, params, &st);
    EXPECT_LE(st.paged.bytesUploaded, budget);
    if (firstDiff < 0.0) firstDiff = maxChannelDiff(last, full);
    ++frames;
  }
  const double d = maxChannelDiff(last, full);
  std::printf("  converged in %d frames (first frame off by %.3f, last by %.2e)\n", frames,
              firstDiff, d);
  EXPECT_GT(frames, 2);
  EXPECT_GT(firstDiff, 0.0);
  EXPECT_EQ(d, 0.0);
  EXPECT_EQ(st.paged.fallbackPixels, 0u);
}

TEST_F(PagedVolumeTest, SkippingSkipsAndChangesNothing) {
  const Phantom& ph = cachedPhantom("dome");
  const double deep = 24.0 * ph.volume.minSpacing();
  Shell shell = Shell::build(ph.mesh, deep, deep);
  const Camera fit = fitCamera(shell, 64);
  const Camera ctx = classicalTestCamera(ph.volume);
  Paged p = build(ph, shell);
  for (int state = 0; state < 2; ++state) {
    // 0: the shell set resident; 1: the coarse level and every other fine brick.
    setPaged(p, shell, kPool, kLots);
    uploadAll(*renderer_, p.coarse);
    std::vector<BuiltBrick> fine;
    for (std::size_t i = 0; i < p.fine.size(); ++i)
      if (state == 0 || i % 2 == 0) fine.push_back(p.fine[i]);
    uploadAll(*renderer_, fine);
    for (RenderMode m : kAllModes)
      for (int view = 0; view < 2; ++view) {
        RenderParams params = phantomParams(ph, m);
        if (view == 1) params.drawSurface = false;
        GpuRenderStats on, off;
        params.emptySpaceSkipping = true;
        ImageRGBA a = view == 0 ? thin(fit, params, &on)
                                : renderer_->renderClassical(ctx, params, &on).value();
        params.emptySpaceSkipping = false;
        ImageRGBA b = view == 0 ? thin(fit, params, &off)
                                : renderer_->renderClassical(ctx, params, &off).value();
        const std::string name = std::string(state == 0 ? "resident_" : "partial_") +
                                 (view == 0 ? "deep_fit_" : "context_") + std::string(toString(m));
        const double d = maxChannelDiff(a, b);
        std::printf(
            "  %-28s ess on vs off max %.2e, skipping px %llu (off: %llu), fallback px "
            "%llu, gpu %.2f vs %.2f ms\n",
            name.c_str(), d, (unsigned long long)on.paged.skippingPixels,
            (unsigned long long)off.paged.skippingPixels,
            (unsigned long long)on.paged.fallbackPixels, on.gpuMs, off.gpuMs);
        EXPECT_LE(d, 1e-6) << name;
        EXPECT_EQ(off.paged.skippingPixels, 0u) << name;
        if (m == RenderMode::Dvr || m == RenderMode::Iso) {
          EXPECT_GT(on.paged.skippingPixels, 0u) << name;
        }
        if (state == 1 && view == 0) {
          EXPECT_GT(on.paged.fallbackPixels, 0u) << name;
        }
      }
  }
}

TEST_F(PagedVolumeTest, MultiviewStereoEqualsSingleViews) {
  const Phantom& ph = cachedPhantom("dome");
  Shell shell = phantomShell(ph);
  Paged p = build(ph, shell);
  setPaged(p, shell, kPool, kLots);
  uploadAll(*renderer_, p.coarse);
  std::vector<BuiltBrick> half;  // half the fine bricks: fallback in the eyes too
  for (std::size_t i = 0; i < p.fine.size(); i += 2) half.push_back(p.fine[i]);
  uploadAll(*renderer_, half);
  Camera left = obliqueCamera(shell, 64, 48), right = left;
  const glm::dvec3 side = 0.04 * glm::length(left.eye - left.target) * left.right();
  left.eye -= side;
  right.eye += side;
  for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso}) {
    const RenderParams params = phantomParams(ph, m);
    for (FrameKind kind : {FrameKind::Thin, FrameKind::Classical}) {
      const Camera l = kind == FrameKind::Thin ? left : classicalTestCamera(ph.volume);
      Camera r = l;
      if (kind == FrameKind::Classical) r.eye += 0.04 * glm::length(l.eye - l.target) * l.right();
      FrameStats st;
      auto both = renderer_->renderViews(
          Frame{kind, {l, kind == FrameKind::Thin ? right : r}, params}, &st);
      ASSERT_TRUE(both.ok()) << both.error().message();
      auto one = renderer_->renderViews(Frame{kind, {l}, params}).value();
      auto two = renderer_->renderViews(Frame{kind, {kind == FrameKind::Thin ? right : r}, params})
                     .value();
      const double d0 = maxChannelDiff((*both)[0], one[0]), d1 = maxChannelDiff((*both)[1], two[0]);
      std::printf("  %s %s stereo vs single: %.2e %.2e (fallback px %llu)\n",
                  kind == FrameKind::Thin ? "thin" : "classical", std::string(toString(m)).c_str(),
                  d0, d1, (unsigned long long)st.paged.fallbackPixels);
      EXPECT_LE(d0, 1e-6);
      EXPECT_LE(d1, 1e-6);
      EXPECT_GT(coverage(one[0]), 0.01);
      EXPECT_GT(compareImages((*both)[0], (*both)[1]).rmse, 0.1);
    }
  }
}

TEST_F(PagedVolumeTest, RejectsBadBricksAndTinyPools) {
  const Phantom& ph = cachedPhantom("dome");
  PyramidSource src(ph.volume, 2);
  auto desc = pagedDesc(src, kBrick, 100, kLots);  // not one slot
  auto r = renderer_->setPagedVolume(desc);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::Unsupported);
  desc.poolBytes = kPool;
  ASSERT_TRUE(renderer_->setPagedVolume(desc).ok());
  BrickUpload bad;
  bad.id = {0, glm::ivec3(1000, 0, 0)};
  bad.uniform = true;
  EXPECT_FALSE(renderer_->uploadBricks(std::span(&bad, 1)).ok());
  std::vector<std::byte> tooFew(10);
  bad.id = {0, glm::ivec3(0)};
  bad.uniform = false;
  bad.voxels = tooFew;
  EXPECT_FALSE(renderer_->uploadBricks(std::span(&bad, 1)).ok());
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());  // back to the whole volume
  EXPECT_EQ(renderer_->pagedVolume(), nullptr);
}

}  // namespace
}  // namespace thinvol::gpu
