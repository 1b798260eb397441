// The streaming part's rendered images (with a Vulkan device): the source's
// bricks through the GPU brick pool (renderer PagedVolume), the thin view
// of the shell at the --fit framing. The first image is drawn once the
// coarsest level is uploaded (pinned; every finer brick falls back to it);
// then level 0's shell bricks (B = 32) are built from the chunk cache and
// uploaded within the per-frame budget, a frame after each upload, until
// all are resident: the last frame is the full-resolution image.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>

#include "BenchContext.hpp"
#include "StreamingSupport.hpp"
#include "renderer/PagedVolume.hpp"
#include "scene/BrickBuilder.hpp"
#include "scene/ChunkCache.hpp"
#include "scene/Residency.hpp"

namespace thinvol::bench {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kBrick = 32;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The (B + 2)³ slot of one brick, its chunks read through the cache.
Result<BuiltBrick> buildFromCache(ChunkCache& cache, int level, glm::ivec3 brick) {
  const std::vector<ChunkKey> keys =
      BrickBuilder::chunksOf(cache.source().level(level), level, kBrick, brick);
  auto chunks = cache.get(keys);
  if (!chunks) return chunks.error();
  auto b = BrickBuilder::fromCache(cache, level, kBrick, brick);
  if (!b) return Error{ErrorCode::Internal, "cache", "a brick's chunks left the cache"};
  return std::move(*b);
}

}  // namespace

Result<nlohmann::json> renderStreamed(BenchContext& ctx, VolumeSource& source, const Shell& shell,
                                      std::uint64_t cacheBytes, int width, double tfMin,
                                      double tfMax) {
  gpu::Renderer& r = *ctx.gpu;
  nlohmann::json out;
  const auto t0 = Clock::now();
  const int top = source.levelCount() - 1;
  ResidencyParams rp;
  const BrickSet fine = shellBricks(shell, rp, source.level(0), kBrick);
  const BrickSet coarse = BrickSet::all(source.level(top).dims, kBrick);
  gpu::PagedVolumeDesc desc;
  for (int l = 0; l < source.levelCount(); ++l) desc.levels.push_back(source.level(l));
  desc.type = source.type();
  desc.valueMin = 0.0;
  desc.valueMax = 65535.0;
  desc.brickSize = kBrick;
  const VkDeviceSize slot = VkDeviceSize(kBrick + 2) * (kBrick + 2) * (kBrick + 2) * 2;
  desc.poolBytes = slot * (fine.size() + coarse.size() + 64);
  // 256 MiB a frame: a few refining frames (each costs seconds on lavapipe).
  desc.uploadBytesPerFrame = VkDeviceSize(256) << 20;
  TV_TRY(r.setPagedVolume(desc));
  TV_TRY(r.setShell(shell));
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  const Camera cam = Camera::fit(lo, hi, width, Camera::fitHeight(lo, hi, width));
  RenderParams p;
  p.mode = RenderMode::Dvr;
  p.tfMin = tfMin;
  p.tfMax = tfMax;

  ChunkCache cache(source, cacheBytes, 0);
  std::vector<BuiltBrick> built;
  for (std::uint64_t k : coarse.keys()) {
    auto b = buildFromCache(cache, top, coarse.brick(k));
    if (!b) return b.error();
    built.push_back(std::move(*b));
  }
  std::vector<gpu::BrickUpload> uploads;
  for (const BuiltBrick& b : built) uploads.push_back(gpu::uploadOf(b));
  auto up = r.uploadBricks(uploads);
  if (!up) return up.error();
  if (up->accepted != uploads.size())
    return Error{ErrorCode::Internal, "gpu", "the coarsest level does not fit the pool"};
  gpu::GpuRenderStats st;
  r.invalidate();
  auto tf = Clock::now();
  auto first = r.renderThin(cam, p, &st);
  if (!first) return first.error();
  out["first_image_frame_ms"] = msSince(tf);
  out["first_image_seconds"] = msSince(t0) / 1e3;
  out["first_image_fallback_pixels"] = st.paged.fallbackPixels;
  // Again, warm (the first frame compiles the paged pipelines).
  r.invalidate();
  tf = Clock::now();
  if (auto again = r.renderThin(cam, p, &st); !again) return again.error();
  out["first_image_warm_frame_ms"] = msSince(tf);

  // Level 0, a batch of bricks at a time (ordered by key: chunk by chunk
  // mostly), a frame after each upload.
  std::vector<double> frames;
  std::size_t next = 0;
  std::vector<BuiltBrick> pending;
  std::size_t uploaded = 0;
  const auto& keys = fine.keys();
  int stalled = 0;
  while (next < keys.size() || !pending.empty()) {
    while (pending.size() < 256 && next < keys.size()) {
      auto b = buildFromCache(cache, 0, fine.brick(keys[next++]));
      if (!b) return b.error();
      pending.push_back(std::move(*b));
    }
    uploads.clear();
    for (const BuiltBrick& b : pending) uploads.push_back(gpu::uploadOf(b));
    auto u = r.uploadBricks(uploads);
    if (!u) return u.error();
    uploaded += u->accepted;
    pending.erase(pending.begin(), pending.begin() + std::ptrdiff_t(u->accepted));
    stalled = u->accepted == 0 ? stalled + 1 : 0;
    if (stalled > 2) return Error{ErrorCode::Internal, "gpu", "the brick pool takes no bricks"};
    if (u->accepted < uploads.size()) {  // this frame's budget is spent: draw it
      r.invalidate();
      auto tr = Clock::now();
      auto img = r.renderThin(cam, p, &st);
      if (!img) return img.error();
      frames.push_back(msSince(tr));
    }
  }
  r.invalidate();
  auto tr = Clock::now();
  auto last = r.renderThin(cam, p, &st);
  if (!last) return last.error();
  const double lastMs = msSince(tr);
  out["full_resolution_seconds"] = msSince(t0) / 1e3;
  out["full_resolution_frame_ms"] = lastMs;
  out["full_resolution_fallback_pixels"] = st.paged.fallbackPixels;
  // What the images show: the share of bright (inked) pixels, and how far
  // the first image is from the final one.
  auto bright = [](const ImageRGBA& img) {
    std::size_t n = 0;
    for (const glm::vec4& px : img.pixels) n += (px.r + px.g + px.b) > 1.5f;
    return double(n) / double(std::max<std::size_t>(img.pixels.size(), 1));
  };
  out["first_image_bright_fraction"] = bright(*first);
  out["full_resolution_bright_fraction"] = bright(*last);
  out["first_vs_full_rmse"] = compareImages(*first, *last).rmse;
  out["refining_frames"] = frames.size();
  out["largest_refining_frame_ms"] =
      frames.empty() ? 0.0 : *std::max_element(frames.begin(), frames.end());
  out["level0_bricks_b32"] = fine.size();
  out["uploaded"] = uploaded;
  out["width"] = cam.width;
  out["height"] = cam.height;
  out["pool_bytes"] = desc.poolBytes;
  out["note"] =
      "seconds from the brick sets' computation (data from the source through a fresh cache), "
      "on this device";
  char line[200];
  std::snprintf(line, sizeof line,
                "streaming render %dx%d: first image %.2f s, full resolution %.2f s (%zu bricks, "
                "largest refining frame %.0f ms)",
                cam.width, cam.height, out["first_image_seconds"].get<double>(),
                out["full_resolution_seconds"].get<double>(), fine.size(),
                out["largest_refining_frame_ms"].get<double>());
  ctx.log(line);
  return out;
}

}  // namespace thinvol::bench
