// miniature_over_thin, miniature_offscreen_over_thin and
// miniature_behind_over_thin: what the world-in-miniature (Frame::miniature)
// costs a thin frame, on the XR app's stereo pair (320 × 240 per eye, 64 mm
// apart; 64 × 48 in --tiny) of the scroll's thin view, GPU timestamps
// (FrameStats::gpuMs), each frame rendered (invalidate); the frame without
// the miniature and the three with it timed in rounds (a, b, c, d, a, ...),
// each ratio over the frame without:
// - on screen: the volume scaled to a third of the panel's width, beside
//   the panel's right edge and below its middle, upright (volume z up, as
//   the XR app's miniaturePlacement), on a pedestal, its outline drawn, in
//   view of both eyes (thin view, classical view, composite);
// - off screen: the same miniature far right of both views, in front of the
//   eyes (the cheap path: the thin frame alone, FrameStats::
//   miniatureComposited false); should be about 1;
// - behind the eyes (miniature_behind_over_thin): box and pedestal wholly
//   behind both eyes' planes (a user turned away): the cheap path too
//   (the detail's behind_composited says which path it took); should be
//   about 1.
// A frame beside the panel not composited, or one off screen composited,
// is an Internal error.
#include <algorithm>
#include <cstdio>

#include "BenchContext.hpp"
#include "scene/Phantoms.hpp"
#include "scene/Shell.hpp"

namespace thinvol::bench {

namespace {

// The volume's box [lo, hi] (physical mm) scaled by s, rotated upright
// (volume x -> world x, y -> -z (away from the eyes), z -> +y (up)) and
// centred at `centre`: the similarity world <- volume.
glm::dmat4 uprightPlacement(const glm::dvec3& lo, const glm::dvec3& hi, double s,
                            const glm::dvec3& centre) {
  const glm::dmat3 R(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0));
  glm::dmat4 T(R * s);
  T[3] = glm::dvec4(centre - R * (s * 0.5 * (lo + hi)), 1.0);
  return T;
}

}  // namespace

Result<void> runMiniatureRatios(BenchContext& ctx, nlohmann::json& out) {
  if (!ctx.gpu) return {};
  gpu::Renderer& r = *ctx.gpu;
  auto scene = loadGpuScene(r, "scroll");
  if (!scene) return scene.error();
  const Phantom* ph = &scene->phantom;
  Shell& shell = scene->shell;

  glm::dvec3 flo, fhi;
  shell.flatBounds(flo, fhi);
  const double panelW = fhi.x - flo.x, midY = 0.5 * (flo.y + fhi.y);
  // The volume's box and its scale: the largest extent a third of the panel's width.
  const glm::dvec3 a = ph->volume.indexToPhysical(glm::dvec3(0.0));
  const glm::dvec3 b = ph->volume.indexToPhysical(glm::dvec3(ph->volume.dims() - glm::ivec3(1)));
  const glm::dvec3 lo = glm::min(a, b), hi = glm::max(a, b), extent = hi - lo;
  const double size = panelW / 3.0;
  const double s = size / std::max({extent.x, extent.y, extent.z});

  // The eyes look at the panel's right edge along -z from 1.2 panel widths:
  // the panel's right half and the miniature beside it in both views.
  const int w = ctx.config.size == BenchSize::Tiny ? 64 : 320, h = w * 3 / 4;
  const double drop = 0.5 * size;  // the box's centre below the panel's middle
  const glm::dvec3 target(fhi.x, midY - 0.5 * drop, 0.0);
  const double distance = 1.2 * panelW;
  Camera eye[2];
  for (int k = 0; k < 2; ++k) {
    Camera& c = eye[k];
    c.kind = Camera::Kind::Perspective;
    c.width = w;
    c.height = h;
    c.fovYDegrees = 40.0;
    c.up = glm::dvec3(0, 1, 0);
    const glm::dvec3 offset((k == 0 ? -32.0 : 32.0), 0.0, 0.0);
    c.target = target + offset;
    c.eye = target + offset + glm::dvec3(0.0, 0.0, distance);
  }
  RenderParams p;
  p.mode = ph->meta.mode;
  p.tfMin = ph->meta.tfMin;
  p.tfMax = ph->meta.tfMax;
  p.iso = ph->meta.iso;
  p.stepVoxels = 0.5;
  const gpu::Frame thin{gpu::FrameKind::Thin, {eye[0], eye[1]}, p, true};

  // Beside the right edge (a gap of 5% of the panel), below its middle; a
  // pedestal of 80% of the footprint from 1% of the size under the box down
  // half the size (the XR app's floor is farther).
  gpu::Miniature m;
  m.params = p;
  m.params.drawSurface = true;  // M_curv and its overlay, as the XR app's
  m.outline = true;
  const glm::dvec3 inset = 0.1 * extent;
  m.pedestal = Box{glm::dvec3(lo.x + inset.x, lo.y + inset.y, lo.z - 0.5 * size / s),
                   glm::dvec3(hi.x - inset.x, hi.y - inset.y, lo.z - 0.01 * size / s)};
  const glm::dvec3 besideCentre(fhi.x + 0.05 * panelW + 0.5 * s * extent.x, midY - drop, 0.0);
  gpu::Frame beside = thin, aside = thin, behind = thin;
  m.worldFromVolume = uprightPlacement(lo, hi, s, besideCentre);
  beside.miniature = m;
  // Off screen: in front of the eyes, two viewing distances right of the
  // panel's edge, far outside both views (the box and the pedestal).
  m.worldFromVolume =
      uprightPlacement(lo, hi, s, besideCentre + glm::dvec3(2.0 * distance, 0.0, 0.0));
  aside.miniature = m;
  // Behind both eyes: the box's nearest point (with the pedestal) a size
  // behind the eyes' plane.
  m.worldFromVolume =
      uprightPlacement(lo, hi, s, glm::dvec3(target.x, target.y, distance + 2.0 * size));
  behind.miniature = m;

  // Which path each frame takes (checked once, outside the timing).
  auto statsOf = [&r](const gpu::Frame& f) {
    r.invalidate();
    return r.renderFrame(f);
  };
  auto onStats = statsOf(beside), asideStats = statsOf(aside), behindStats = statsOf(behind);
  for (const auto* st : {&onStats, &asideStats, &behindStats})
    if (!*st) return st->error();
  if (!onStats->miniatureComposited)
    return Error{ErrorCode::Internal, "bench", "the miniature beside the panel is not on screen"};
  if (asideStats->miniatureComposited)
    return Error{ErrorCode::Internal, "bench", "the miniature off screen was composited"};
  const glm::ivec4 area = onStats->miniatureArea;
  const double areaFraction = double(area.z - area.x) * double(area.w - area.y) / double(w * h);

  // GPU time of renderFrame into the renderer's own target (no readback).
  auto frame = [&r](const gpu::Frame& f) -> GpuRender {
    return [&r, &f](gpu::GpuRenderStats* st) -> Result<ImageRGBA> {
      auto fs = r.renderFrame(f);
      if (!fs) return fs.error();
      if (fs->reused) return Error{ErrorCode::Internal, "bench", "a timed frame was reused"};
      st->gpuMs = fs->gpuMs;
      return ImageRGBA{};
    };
  };
  const GpuRender renders[] = {frame(thin), frame(beside), frame(aside), frame(behind)};
  auto t = timeRenderRounds(r, renders, ctx.sizes.warmup, ctx.sizes.repeats);
  if (!t) return t.error();
  const Timing &thinT = (*t)[0], &onT = (*t)[1], &asideT = (*t)[2], &behindT = (*t)[3];
  const char* names[] = {"miniature_over_thin", "miniature_offscreen_over_thin",
                         "miniature_behind_over_thin"};
  if (thinT.gpuMs <= 0.0 || onT.gpuMs <= 0.0 || asideT.gpuMs <= 0.0 || behindT.gpuMs <= 0.0) {
    for (const char* name : names)
      out["ratios_not_measured"][name] = "the device has no GPU timestamps";
    return {};
  }
  const double ratio[] = {onT.gpuMs / thinT.gpuMs, asideT.gpuMs / thinT.gpuMs,
                          behindT.gpuMs / thinT.gpuMs};
  for (int k = 0; k < 3; ++k) out["ratios"][names[k]] = ratio[k];
  out["miniature_detail"] = {{"width", w},
                             {"height", h},
                             {"views", 2},
                             {"thin_gpu_ms", thinT.gpuMs},
                             {"miniature_gpu_ms", onT.gpuMs},
                             {"offscreen_gpu_ms", asideT.gpuMs},
                             {"behind_gpu_ms", behindT.gpuMs},
                             {"thin_frame_ms", thinT.frameMs},
                             {"miniature_frame_ms", onT.frameMs},
                             {"offscreen_frame_ms", asideT.frameMs},
                             {"behind_frame_ms", behindT.frameMs},
                             {"miniature_over_thin", ratio[0]},
                             {"miniature_offscreen_over_thin", ratio[1]},
                             {"miniature_behind_over_thin", ratio[2]},
                             {"miniature_area_fraction", areaFraction},
                             {"on_screen_composited", onStats->miniatureComposited},
                             {"offscreen_composited", asideStats->miniatureComposited},
                             {"behind_composited", behindStats->miniatureComposited}};
  char line[260];
  std::snprintf(line, sizeof line,
                "miniature_over_thin: thin %.2f ms; with the miniature (%.1f%% of the pixels) "
                "%.2f ms, ratio %.3f; off screen %.2f ms, ratio %.3f; behind the eyes%s %.2f ms, "
                "ratio %.3f",
                thinT.gpuMs, 100.0 * areaFraction, onT.gpuMs, ratio[0], asideT.gpuMs, ratio[1],
                behindStats->miniatureComposited ? " (composited)" : "", behindT.gpuMs, ratio[2]);
  ctx.log(line);
  return {};
}

}  // namespace thinvol::bench
