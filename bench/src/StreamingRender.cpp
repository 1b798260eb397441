// The streaming part's rendered images (with a Vulkan device), through the
// product's path: renderer VolumeStreamer (what render, desktop and xr
// use), the thin view of the shell at the --fit framing. Frames are drawn
// as the desktop would: pump, and render when the page table changed; the
// first image is the first frame once the coarsest level is resident
// (every finer brick falls back to it), the last frame is the full
// resolution one.
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "BenchContext.hpp"
#include "StreamingSupport.hpp"
#include "renderer/VolumeStreamer.hpp"

namespace thinvol::bench {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kBrick = 32;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

Result<nlohmann::json> renderStreamed(BenchContext& ctx, VolumeSource& source, const Shell& shell,
                                      std::uint64_t cacheBytes, int width, double tfMin,
                                      double tfMax) {
  gpu::Renderer& r = *ctx.gpu;
  nlohmann::json out;
  // The render's own memory: VmHWM reset here (on lavapipe the pool and the
  // pipelines are host memory too).
  const ProcessMemory before = processMemory();
  resetPeakRss();
  const auto t0 = Clock::now();
  gpu::StreamRegion region;
  region.shell = &shell;
  gpu::StreamerOptions so;
  so.brickSize = kBrick;
  so.cacheBytes = cacheBytes;
  // 256 MiB a pump: a few refining frames (each costs seconds on lavapipe).
  so.uploadBytesPerPump = VkDeviceSize(256) << 20;
  auto streamer = gpu::VolumeStreamer::create(r, source, region, so);
  if (!streamer) return streamer.error();
  gpu::VolumeStreamer& s = **streamer;
  TV_TRY(r.setShell(shell));
  out["plan_seconds"] = msSince(t0) / 1e3;
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  const Camera cam = Camera::fit(lo, hi, width, Camera::fitHeight(lo, hi, width));
  RenderParams p;
  p.mode = RenderMode::Dvr;
  p.tfMin = tfMin;
  p.tfMax = tfMax;

  // The coarsest level first.
  gpu::StreamProgress pr;
  for (;;) {
    if (auto c = s.pump(); !c) return c.error();
    pr = s.progress();
    if (pr.coarseResident == pr.coarseWanted) break;
    s.cache().waitArrived(0.05);
  }
  gpu::GpuRenderStats st;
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

  // Then level 0 as it arrives: a frame whenever a pump budget's worth of
  // bricks came in since the last one (on lavapipe a frame costs seconds,
  // against milliseconds on a GPU: a frame per pump would measure the
  // rasteriser, not the streaming).
  std::vector<double> frames;
  const std::uint64_t slot = std::uint64_t(kBrick + 2) * (kBrick + 2) * (kBrick + 2) * 2;
  std::uint64_t drawnResident = pr.resident;
  while (!pr.complete()) {
    auto changed = s.pump();
    if (!changed) return changed.error();
    pr = s.progress();
    if (*changed && !pr.complete() &&
        (pr.resident - drawnResident) * slot >= so.uploadBytesPerPump) {
      drawnResident = pr.resident;
      auto tr = Clock::now();
      auto img = r.renderThin(cam, p, &st);
      if (!img) return img.error();
      frames.push_back(msSince(tr));
    } else if (!*changed) {
      s.cache().waitArrived(0.05);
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
  out["level0_bricks_b32"] = s.plan().drawn.size();
  out["drawn_level"] = pr.drawnLevel;
  out["bricks_resident"] = pr.resident;
  out["chunk_bytes_read"] = pr.bytesRead;
  out["cache_high_water_bytes"] = pr.cacheHighWater;
  const ProcessMemory after = processMemory();
  out["rss"] = {{"before_bytes", before.rssBytes},
                {"peak_bytes", after.peakBytes},
                {"peak_over_before_bytes",
                 after.peakBytes > before.rssBytes ? after.peakBytes - before.rssBytes : 0},
                {"peak_was_reset", after.peakWasReset}};
  out["width"] = cam.width;
  out["height"] = cam.height;
  out["pool_bytes"] = pr.poolBytes;
  out["note"] =
      "seconds from the VolumeStreamer's creation (its plan: the shell's brick sets; data from "
      "the source through a fresh cache), "
      "on this device";
  char line[200];
  std::snprintf(line, sizeof line,
                "streaming render %dx%d: first image %.2f s, full resolution %.2f s (%zu bricks, "
                "largest refining frame %.0f ms)",
                cam.width, cam.height, out["first_image_seconds"].get<double>(),
                out["full_resolution_seconds"].get<double>(), s.plan().drawn.size(),
                out["largest_refining_frame_ms"].get<double>());
  ctx.log(line);
  return out;
}

}  // namespace thinvol::bench
