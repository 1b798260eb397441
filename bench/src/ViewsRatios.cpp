// multiview_over_two_pass and unchanged_frame_renders (issue 6 item 2), on
// the renderer's frames of views:
// - one multiview stereo pass (Frame::multiview) ÷ one pass per view, the
//   same stereo pair of the scroll's thin view (64 mm apart, perspective),
//   GPU timestamps around all of a frame's passes, timed alternately;
// - the renders the renderer issues (rendersIssued) over 100 frames with
//   nothing changed after a first one: should be 0.
#include <cstdio>

#include "BenchContext.hpp"
#include "scene/Phantoms.hpp"
#include "scene/Shell.hpp"

namespace thinvol::bench {

Result<void> runViewsRatios(BenchContext& ctx, nlohmann::json& out) {
  if (!ctx.gpu) return {};
  auto scene = loadGpuScene(*ctx.gpu, "scroll");
  if (!scene) return scene.error();
  const Phantom* ph = &scene->phantom;
  Shell& shell = scene->shell;

  // A stereo pair looking at M_flat's centre from 1.2 of its width away.
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const int w = ctx.sizes.table1Side, h = ctx.sizes.table1Side * 3 / 4;
  Camera eye[2];
  for (int k = 0; k < 2; ++k) {
    Camera& c = eye[k];
    c.kind = Camera::Kind::Perspective;
    c.width = w;
    c.height = h;
    c.fovYDegrees = 40.0;
    c.up = glm::dvec3(0, 1, 0);
    const glm::dvec3 offset((k == 0 ? -32.0 : 32.0), 0.0, 0.0);  // 64 mm apart
    c.target = centre + offset;
    c.eye = centre + offset + glm::dvec3(0.0, 0.0, 1.2 * (hi.x - lo.x));
  }
  RenderParams p;
  p.mode = ph->meta.mode;
  p.tfMin = ph->meta.tfMin;
  p.tfMax = ph->meta.tfMax;
  p.iso = ph->meta.iso;
  p.stepVoxels = 0.5;
  gpu::Frame multi{gpu::FrameKind::Thin, {eye[0], eye[1]}, p, true};
  gpu::Frame twoPass = multi;
  twoPass.multiview = false;
  auto frameMs = [&](const gpu::Frame& f) -> GpuRender {
    return [&ctx, &f](gpu::GpuRenderStats* s) -> Result<ImageRGBA> {
      auto st = ctx.gpu->renderFrame(f);
      if (!st) return st.error();
      s->gpuMs = st->gpuMs;
      return ctx.gpu->readView(1);
    };
  };
  auto pair = timeRenderPair(*ctx.gpu, frameMs(multi), frameMs(twoPass), ctx.sizes.warmup,
                             ctx.sizes.repeats);
  if (!pair) return pair.error();
  const Timing& m = pair->first;
  const Timing& t = pair->second;
  const std::optional<double> ratio = gpuRatio(m.gpuMs, t.gpuMs);
  const std::string text = putGpuRatio(out, "multiview_over_two_pass", ratio);
  out["multiview_detail"] = {{"multiview_gpu_ms", m.gpuMs},
                             {"two_pass_gpu_ms", t.gpuMs},
                             {"multiview_frame_ms", m.frameMs},
                             {"two_pass_frame_ms", t.frameMs},
                             {"ratio", ratio ? nlohmann::json(*ratio) : nlohmann::json()},
                             {"right_view_rmse", compareImages(m.image, t.image).rmse},
                             {"width", w},
                             {"height", h}};
  char line[200];
  std::snprintf(line, sizeof line,
                "multiview_over_two_pass: multiview %.2f ms, two passes %.2f ms, ratio %s",
                m.gpuMs, t.gpuMs, text.c_str());
  ctx.log(line);

  // 100 frames with nothing changed after the first: the renders issued.
  ctx.gpu->invalidate();
  auto first = ctx.gpu->renderFrame(multi);
  if (!first) return first.error();
  const std::uint64_t before = ctx.gpu->rendersIssued();
  int reused = 0;
  for (int i = 0; i < 100; ++i) {
    auto st = ctx.gpu->renderFrame(multi);
    if (!st) return st.error();
    reused += st->reused ? 1 : 0;
  }
  const std::uint64_t renders = ctx.gpu->rendersIssued() - before;
  out["ratios"]["unchanged_frame_renders"] = renders;
  out["unchanged_frames_detail"] = {
      {"frames", 100}, {"renders_issued", renders}, {"reported_reused", reused}};
  ctx.log("unchanged_frame_renders: " + std::to_string(renders) + " renders over 100 frames");
  return {};
}

}  // namespace thinvol::bench
