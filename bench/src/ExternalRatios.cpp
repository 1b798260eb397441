// external_over_offscreen and two_view_over_two_frames (issue 5 notes): what
// writing a frame into caller-owned images (an XR swapchain's, a window's)
// costs on top of rendering it, on the renderer's frames of views:
// - a multiview stereo pair of the scroll's thin view rendered into two
//   external R8G8B8A8_SRGB images (one per eye, as the XR app's two
//   swapchains) ÷ the same frame into the renderer's own target only; wall
//   time of renderFrame (no readback), timed alternately;
// - the two-view multiview frame ÷ two one-view frames (the eyes one after
//   the other), both into the renderer's target only, timed alternately;
// - a reused (unchanged) frame written again into external images, copied
//   from the renderer's 8-bit copy of the views (ExternalImage::transferDst)
//   against converted again by the pass: what an idle window or a still
//   head costs.
#include <chrono>
#include <cstdio>

#include "BenchContext.hpp"
#include "renderer/GpuImage.hpp"
#include "scene/Phantoms.hpp"
#include "scene/Shell.hpp"

namespace thinvol::bench {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Medians of renderFrame's wall time over unchanged frames (after one that
// renders), alternating outputs a and b: a, b, a, b, ...
Result<std::pair<double, double>> reusedFrameMs(gpu::Renderer& r, const gpu::Frame& f,
                                                std::span<const gpu::ExternalImage> a,
                                                std::span<const gpu::ExternalImage> b,
                                                int repeats) {
  r.invalidate();
  TV_TRY(r.renderFrame(f, a));
  std::vector<double> ms[2];
  for (int i = 0; i < 2 * repeats; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    auto st = r.renderFrame(f, i % 2 ? b : a);
    ms[i % 2].push_back(msSince(t0));
    if (!st) return st.error();
    if (!st->reused)
      return Error{ErrorCode::Internal, "bench", "an unchanged frame was rendered again"};
  }
  return std::pair{median(ms[0]), median(ms[1])};
}

}  // namespace

Result<void> runExternalRatios(BenchContext& ctx, nlohmann::json& out) {
  if (!ctx.gpu) return {};
  gpu::Renderer& r = *ctx.gpu;
  auto scene = loadGpuScene(r, "scroll");
  if (!scene) return scene.error();
  const Phantom* ph = &scene->phantom;
  Shell& shell = scene->shell;

  // The XR app's eye size (320 × 240, `thinvol xr`'s default) but in --tiny.
  const int w = ctx.config.size == BenchSize::Tiny ? 64 : 320, h = w * 3 / 4;
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  const glm::dvec3 centre = 0.5 * (lo + hi);
  Camera eye[2];
  for (int k = 0; k < 2; ++k) {
    Camera& c = eye[k];
    c.kind = Camera::Kind::Perspective;
    c.width = w;
    c.height = h;
    c.fovYDegrees = 40.0;
    const glm::dvec3 offset((k == 0 ? -32.0 : 32.0), 0.0, 0.0);
    c.target = centre + offset;
    c.eye = centre + offset + glm::dvec3(0.0, 0.0, 1.2 * (hi.x - lo.x));
  }
  RenderParams p;
  p.mode = ph->meta.mode;
  p.tfMin = ph->meta.tfMin;
  p.tfMax = ph->meta.tfMax;
  p.iso = ph->meta.iso;
  p.stepVoxels = 0.5;
  const gpu::Frame stereo{gpu::FrameKind::Thin, {eye[0], eye[1]}, p, true};

  // Two sets of two per-eye images, as two XR swapchains' images would be.
  gpu::MemoryAllocator alloc(r.device());
  std::vector<gpu::GpuImage> images;
  for (int i = 0; i < 4; ++i) {
    VkImageCreateInfo info = gpu::imageInfo(
        VK_IMAGE_TYPE_2D, VK_FORMAT_R8G8B8A8_SRGB, {std::uint32_t(w), std::uint32_t(h), 1},
        VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
            VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
    auto img = gpu::GpuImage::create(r.device(), alloc, info, VK_IMAGE_VIEW_TYPE_2D,
                                     "bench external image " + std::to_string(i));
    if (!img) return img.error();
    images.push_back(std::move(*img));
  }
  auto outputsOf = [&](int first, bool transferDst) {
    std::vector<gpu::ExternalImage> o;
    for (int k = 0; k < 2; ++k)
      o.push_back({images[std::size_t(first + k)].handle(), VK_FORMAT_R8G8B8A8_SRGB, w, h, 0,
                   VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                   transferDst});
    return o;
  };
  const std::vector<gpu::ExternalImage> setA = outputsOf(0, true), setB = outputsOf(2, false);

  // Wall time of renderFrame only: the GpuRender contract wants an image,
  // none is read back (that is not part of an XR or window frame).
  auto frameInto = [&r](const gpu::Frame& f, std::span<const gpu::ExternalImage> o) -> GpuRender {
    return [&r, &f, o](gpu::GpuRenderStats* s) -> Result<ImageRGBA> {
      auto st = r.renderFrame(f, o);
      if (!st) return st.error();
      s->gpuMs = st->gpuMs;
      return ImageRGBA{};
    };
  };
  auto ext = timeRenderPair(r, frameInto(stereo, setA), frameInto(stereo, {}), ctx.sizes.warmup,
                            ctx.sizes.repeats);
  if (!ext) return ext.error();
  const double ratio = ext->first.frameMs / ext->second.frameMs;
  out["ratios"]["external_over_offscreen"] = ratio;

  // Two one-view frames (the eyes one after the other) against the pair.
  const gpu::Frame left{gpu::FrameKind::Thin, {eye[0]}, p, true};
  const gpu::Frame right{gpu::FrameKind::Thin, {eye[1]}, p, true};
  auto twoFrames = [&](gpu::GpuRenderStats* s) -> Result<ImageRGBA> {
    auto a = r.renderFrame(left);
    if (!a) return a.error();
    auto b = r.renderFrame(right);
    if (!b) return b.error();
    s->gpuMs = a->gpuMs + b->gpuMs;
    return ImageRGBA{};
  };
  auto views =
      timeRenderPair(r, frameInto(stereo, {}), twoFrames, ctx.sizes.warmup, ctx.sizes.repeats);
  if (!views) return views.error();
  const double viewsRatio = views->first.frameMs / views->second.frameMs;
  out["ratios"]["two_view_over_two_frames"] = viewsRatio;

  auto reused = reusedFrameMs(r, stereo, setA, setB, std::max(4, 2 * ctx.sizes.repeats));
  if (!reused) return reused.error();
  const auto [copiedMs, drawnMs] = *reused;

  out["external_detail"] = {{"width", w},
                            {"height", h},
                            {"views", 2},
                            {"format", "R8G8B8A8_SRGB"},
                            {"external_frame_ms", ext->first.frameMs},
                            {"offscreen_frame_ms", ext->second.frameMs},
                            {"external_gpu_ms", ext->first.gpuMs},
                            {"offscreen_gpu_ms", ext->second.gpuMs},
                            {"external_over_offscreen", ratio},
                            {"multiview_two_view_ms", views->first.frameMs},
                            {"two_one_view_frames_ms", views->second.frameMs},
                            {"multiview_two_view_gpu_ms", views->first.gpuMs},
                            {"two_one_view_frames_gpu_ms", views->second.gpuMs},
                            {"two_view_over_two_frames", viewsRatio},
                            {"reused_copied_ms", copiedMs},
                            {"reused_drawn_ms", drawnMs}};
  char line[240];
  std::snprintf(line, sizeof line,
                "external_over_offscreen: %.2f ms into 2 SRGB images, %.2f ms offscreen, ratio "
                "%.3f; two views %.2f ms, two frames %.2f ms; reused: copied %.2f, drawn %.2f ms",
                ext->first.frameMs, ext->second.frameMs, ratio, views->first.frameMs,
                views->second.frameMs, copiedMs, drawnMs);
  ctx.log(line);
  return {};
}

}  // namespace thinvol::bench
