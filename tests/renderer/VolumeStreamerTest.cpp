// VolumeStreamer (a chunked source through the brick pool): at completion
// the thin view equals the whole-volume render bit for bit and the CPU
// reference within the suite's bound; while level 0's reads are held the
// coarsest level is drawn (pump() never waits for them) and the image
// converges once they arrive; a strip of the shell with a cache and a pool
// a quarter of the volume renders right and reads only its bricks; a pool
// too small for level 0 draws level 1; an edit of the region streams the
// new bricks.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "MarchTestUtil.hpp"
#include "PagedTestUtil.hpp"
#include "RendererTestUtil.hpp"
#include "renderer/Renderer.hpp"
#include "renderer/VolumeStreamer.hpp"
#include "scene/CpuRenderer.hpp"

namespace thinvol::gpu {
namespace {

using namespace thinvol::test;

// The faces whose M_flat centroid has x below the fraction's cut, with their
// vertices (a strip of the sheet).
MeshPair strip(const MeshPair& m, double fraction) {
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& p : m.flat) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const double cut = lo.x + fraction * (hi.x - lo.x);
  MeshPair out;
  std::vector<int> map(m.flat.size(), -1);
  for (const auto& f : m.faces) {
    const double cx = (m.flat[f[0]].x + m.flat[f[1]].x + m.flat[f[2]].x) / 3.0;
    if (cx > cut) continue;
    Face g;
    for (int e = 0; e < 3; ++e) {
      int& v = map[f[e]];
      if (v < 0) {
        v = int(out.flat.size());
        out.flat.push_back(m.flat[f[e]]);
        out.curved.push_back(m.curved[f[e]]);
      }
      g[e] = std::uint32_t(v);
    }
    out.faces.push_back(g);
  }
  return out;
}

class VolumeStreamerTest : public ValidatedRendererTest {
 protected:
  ImageRGBA thin(const Camera& cam, const RenderParams& p, GpuRenderStats* st = nullptr) {
    auto img = renderer_->renderThin(cam, p, st);
    EXPECT_TRUE(img.ok()) << (img.ok() ? "" : img.error().message());
    return img.ok() ? std::move(*img) : ImageRGBA();
  }
  ImageRGBA whole(const Volume& v, const Shell& shell, const Camera& cam, const RenderParams& p) {
    EXPECT_TRUE(renderer_->setVolume(v).ok());
    EXPECT_TRUE(renderer_->setShell(shell).ok());
    return thin(cam, p);
  }
  static StreamerOptions options(int brick, std::uint64_t cache,
                                 VkDeviceSize gpu) {
    StreamerOptions o;
    o.brickSize = brick;
    o.cacheBytes = cache;
    o.gpuMemory = gpu;
    return o;
  }
  static StreamRegion region(const Shell& shell, const RenderParams& p) {
    StreamRegion r;
    r.shell = &shell;
    r.params = ResidencyParams::forRender(p);
    return r;
  }
};

TEST_F(VolumeStreamerTest, CompleteStreamEqualsWholeVolumeAndCpu) {
  const Phantom& ph = cachedPhantom("scroll");
  Shell shell = phantomShell(ph);
  const Camera cam = fitCamera(shell, 96);
  for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso}) {
    const RenderParams p = phantomParams(ph, m);
    const ImageRGBA ref = whole(ph.volume, shell, cam, p);
    PyramidSource src(ph.volume, 3, 32);
    auto s = VolumeStreamer::create(*renderer_, src, region(shell, p),
                                    options(32, 64 << 20, 64 << 20));
    ASSERT_TRUE(s.ok()) << s.error().message();
    ASSERT_TRUE(renderer_->setShell(shell).ok());
    auto done = (*s)->waitComplete(30.0);
    ASSERT_TRUE(done.ok()) << done.error().message();
    ASSERT_TRUE(*done);
    const StreamProgress pr = (*s)->progress();
    EXPECT_EQ(pr.resident, pr.wanted);
    EXPECT_EQ(pr.drawnLevel, 0);
    EXPECT_EQ(pr.coarseWanted, 1u);  // level 2 (32 x 32 x 22): one brick
    EXPECT_GT(pr.bytesRead, 0u);
    GpuRenderStats st;
    const ImageRGBA img = thin(cam, p, &st);
    EXPECT_EQ(maxChannelDiff(img, ref), 0.0) << toString(m);
    EXPECT_EQ(st.paged.fallbackPixels, 0u);
    const ImageDiff c = compareImages(img, renderThinCpu(ph.volume, shell, cam, p));
    EXPECT_LE(c.maxAbs, 1.0) << toString(m);
    // Nothing more to do: pump uploads nothing, the frame is reused.
    auto again = (*s)->pump();
    ASSERT_TRUE(again.ok());
    EXPECT_FALSE(*again);
  }
}

TEST_F(VolumeStreamerTest, CoarsestLevelDrawnWhileLevelZeroReadsAreHeld) {
  const Phantom& ph = cachedPhantom("scroll");
  Shell shell = phantomShell(ph);
  const Camera cam = fitCamera(shell, 96);
  const RenderParams p = phantomParams(ph, RenderMode::Dvr);
  const ImageRGBA ref = whole(ph.volume, shell, cam, p);
  PyramidSource src(ph.volume, 3, 32);
  src.setGate(false);
  auto s = VolumeStreamer::create(*renderer_, src, region(shell, p),
                                  options(32, 64 << 20, 64 << 20));
  ASSERT_TRUE(s.ok()) << s.error().message();
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  // Pump as a frame loop would: returns at once although level 0 is held.
  StreamProgress pr;
  for (int i = 0; i < 400 && pr.coarseResident < pr.coarseWanted + (i == 0); ++i) {
    ASSERT_TRUE((*s)->pump().ok());
    pr = (*s)->progress();
    if (pr.coarseResident < pr.coarseWanted) (*s)->cache().waitArrived(0.02);
  }
  ASSERT_EQ(pr.coarseResident, pr.coarseWanted);
  EXPECT_LT(pr.resident, pr.wanted);
  GpuRenderStats st;
  const ImageRGBA coarse = thin(cam, p, &st);
  EXPECT_GT(st.paged.fallbackPixels, 0u);
  const double alpha = [&] {
    double a = 0.0;
    for (const auto& px : coarse.pixels) a += px.a;
    return a;
  }();
  EXPECT_GT(alpha, 0.0) << "the coarse level draws something";
  EXPECT_GT(maxChannelDiff(coarse, ref), 0.0);
  src.setGate(true);
  auto done = (*s)->waitComplete(30.0);
  ASSERT_TRUE(done.ok() && *done);
  EXPECT_EQ(maxChannelDiff(thin(cam, p), ref), 0.0);
}

TEST_F(VolumeStreamerTest, QuarterSizedCacheAndPoolRenderAStripRight) {
  const Phantom& ph = cachedPhantom("scroll");
  Shell shell = Shell::build(strip(ph.mesh, 0.05), ph.meta.front, ph.meta.back);
  const Camera cam = fitCamera(shell, 64);
  const RenderParams p = phantomParams(ph, RenderMode::Dvr);
  const ImageRGBA ref = whole(ph.volume, shell, cam, p);
  const std::uint64_t quarter = ph.volume.byteSize() / 4;
  PyramidSource src(ph.volume, 3, 16);
  auto need = VolumeStreamer::planRegion(src, region(shell, p), options(16, 0, 0),
                                         ~VkDeviceSize(0));
  ASSERT_TRUE(need.ok());
  std::printf("  strip: level 0 %zu bricks, coarse %zu\n", need->drawn.size(), need->coarse.size());
  auto s = VolumeStreamer::create(*renderer_, src, region(shell, p),
                                  options(16, quarter, quarter));
  ASSERT_TRUE(s.ok()) << s.error().message();
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  EXPECT_EQ((*s)->plan().drawnLevel, 0);
  EXPECT_LE((*s)->plan().poolBytes, quarter);
  auto done = (*s)->waitComplete(30.0);
  ASSERT_TRUE(done.ok() && *done);
  const StreamProgress pr = (*s)->progress();
  std::printf("  strip: %llu bricks, %llu bytes read of %zu, cache high-water %llu of %llu\n",
              (unsigned long long)pr.wanted, (unsigned long long)pr.bytesRead,
              ph.volume.byteSize(), (unsigned long long)pr.cacheHighWater,
              (unsigned long long)quarter);
  EXPECT_LE(pr.cacheHighWater, quarter);
  EXPECT_LT(pr.bytesRead, ph.volume.byteSize());
  EXPECT_EQ(maxChannelDiff(thin(cam, p), ref), 0.0);
}

TEST_F(VolumeStreamerTest, PoolTooSmallForLevelZeroDrawsLevelOne) {
  const Phantom& ph = cachedPhantom("scroll");
  Shell shell = phantomShell(ph);
  const RenderParams p = phantomParams(ph, RenderMode::Dvr);
  PyramidSource src(ph.volume, 3, 32);
  const StreamerOptions o = options(16, 64 << 20, 0);
  auto level0 = VolumeStreamer::planRegion(src, region(shell, p), o, ~VkDeviceSize(0));
  ASSERT_TRUE(level0.ok());
  // Half of level 0's need: level 1 fits.
  const VkDeviceSize slot = 18 * 18 * 18;
  const VkDeviceSize need = (level0->drawn.size() + level0->coarse.size()) * slot;
  auto plan = VolumeStreamer::planRegion(src, region(shell, p), o, need / 2);
  ASSERT_TRUE(plan.ok()) << plan.error().message();
  EXPECT_EQ(plan->drawnLevel, 1);
  // Nothing fits: one error.
  auto none = VolumeStreamer::planRegion(src, region(shell, p), o, 1024);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, ErrorCode::Unsupported);
  // Streamed at level 1: it completes and is drawn.
  StreamerOptions small = o;
  small.gpuMemory = need / 2;
  auto s = VolumeStreamer::create(*renderer_, src, region(shell, p), small);
  ASSERT_TRUE(s.ok()) << s.error().message();
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  auto done = (*s)->waitComplete(30.0);
  ASSERT_TRUE(done.ok() && *done);
  const ImageRGBA img = thin(fitCamera(shell, 64), p);
  double alpha = 0.0;
  for (const auto& px : img.pixels) alpha += px.a;
  EXPECT_GT(alpha, 0.0);
}

TEST_F(VolumeStreamerTest, GrownRegionStreamsTheNewBricks) {
  const Phantom& ph = cachedPhantom("scroll");
  Shell narrow = Shell::build(strip(ph.mesh, 0.2), ph.meta.front, ph.meta.back);
  Shell wide = Shell::build(strip(ph.mesh, 0.4), ph.meta.front, ph.meta.back);
  const RenderParams p = phantomParams(ph, RenderMode::Dvr);
  const Camera cam = fitCamera(wide, 64);
  const ImageRGBA ref = whole(ph.volume, wide, cam, p);
  PyramidSource src(ph.volume, 3, 16);
  StreamerOptions o = options(16, 64 << 20, 64 << 20);
  auto s = VolumeStreamer::create(*renderer_, src, region(narrow, p), o);
  ASSERT_TRUE(s.ok()) << s.error().message();
  ASSERT_TRUE(renderer_->setShell(wide).ok());
  ASSERT_TRUE((*s)->waitComplete(30.0).value());
  const std::uint64_t before = (*s)->progress().wanted;
  ASSERT_TRUE((*s)->setRegion(region(wide, p)).ok());
  EXPECT_GT((*s)->progress().wanted, before);
  EXPECT_LT((*s)->progress().resident, (*s)->progress().wanted);
  ASSERT_TRUE((*s)->waitComplete(30.0).value());
  EXPECT_EQ(maxChannelDiff(thin(cam, p), ref), 0.0);
}

// A frame loop's pump stops building once its time is spent: with a budget
// below one brick's build, each pump uploads one fine brick (the coarsest
// level is not held to it).
TEST_F(VolumeStreamerTest, PumpStopsAtItsTimeBudget) {
  const Phantom& ph = cachedPhantom("scroll");
  Shell shell = Shell::build(strip(ph.mesh, 0.2), ph.meta.front, ph.meta.back);
  const RenderParams p = phantomParams(ph, RenderMode::Dvr);
  PyramidSource src(ph.volume, 3, 16);
  StreamerOptions o = options(16, 64 << 20, 64 << 20);
  o.buildSecondsPerPump = 1e-9;
  auto s = VolumeStreamer::create(*renderer_, src, region(shell, p), o);
  ASSERT_TRUE(s.ok()) << s.error().message();
  // Everything read first, so that only the budget limits a pump.
  for (int i = 0; i < 200 && !(*s)->progress().complete(); ++i) {
    const std::uint64_t before = (*s)->progress().resident;
    const bool coarseDone = (*s)->progress().coarseResident == (*s)->progress().coarseWanted;
    ASSERT_TRUE((*s)->pump().ok());
    (*s)->cache().waitIdle(5.0);
    const std::uint64_t after = (*s)->progress().resident;
    if (coarseDone) {
      EXPECT_LE(after - before, 1u) << "pump " << i;
    }
  }
  EXPECT_TRUE((*s)->progress().complete());
}

// setViews: the chunks of what a zoomed-in view sees are read first.
TEST_F(VolumeStreamerTest, ChunksInTheViewAreReadFirst) {
  const Phantom& ph = cachedPhantom("scroll");
  Shell shell = phantomShell(ph);
  const RenderParams p = phantomParams(ph, RenderMode::Dvr);
  // An orthographic view of one end of M_flat, a sixth of it wide.
  Camera cam = fitCamera(shell, 64);
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  cam.orthoHeight /= 6.0;
  cam.orthoWidth /= 6.0;
  const double x = lo.x + cam.orthoWidth / 2.0;
  cam.eye.x = cam.target.x = x;
  PyramidSource src(ph.volume, 3, 16);
  src.setGate(false);
  StreamerOptions o = options(16, 64 << 20, 64 << 20);
  o.loaderThreads = 1;
  auto s = VolumeStreamer::create(*renderer_, src, region(shell, p), o);
  ASSERT_TRUE(s.ok()) << s.error().message();
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  const Camera views[] = {cam};
  (*s)->setViews(views, false);
  ASSERT_TRUE((*s)->pump().ok());
  // The loader's first level-0 call (held at the gate) is its first batch.
  std::vector<ChunkKey> first;
  for (int i = 0; i < 500 && first.empty(); ++i) {
    for (const ChunkKey& k : src.order())
      if (k.level == 0) first.push_back(k);
    if (first.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(first.empty());
  const std::size_t batch = src.calls().back();
  first.resize(std::min(first.size(), batch));
  // Each is near a vertex the view sees (its M_curv point within the reach
  // and a chunk's diagonal of the chunk's box).
  const double reach = std::max(ph.meta.front, ph.meta.back) + 16.0 * std::sqrt(3.0) *
                                                                   ph.volume.minSpacing() * 2.0;
  auto nearVisible = [&](const ChunkKey& k) {
    const glm::dvec3 c = ph.volume.indexToPhysical(glm::dvec3(k.chunk * 16) + 8.0);
    for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
      const glm::dvec2 q = cam.project(shell.mesh.flat[v]);
      if (q.x < 0 || q.y < 0 || q.x > cam.width || q.y > cam.height) continue;
      if (glm::length(shell.mesh.curved[v] - c) <= reach) return true;
    }
    return false;
  };
  for (const ChunkKey& k : first)
    EXPECT_TRUE(nearVisible(k)) << k.chunk.x << "," << k.chunk.y << "," << k.chunk.z;
  src.setGate(true);
  ASSERT_TRUE((*s)->waitComplete(30.0).value());
  // Ordered by key alone the first batch would not be the view's: some
  // chunk read later is far from it.
  bool someFar = false;
  for (const ChunkKey& k : src.order())
    if (k.level == 0) someFar = someFar || !nearVisible(k);
  EXPECT_TRUE(someFar);
}

}  // namespace
}  // namespace thinvol::gpu
