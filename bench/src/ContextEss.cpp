// ess_speedup_context (issue 6 item 2): the classical view of the scroll
// (`thinvol render --demo scroll --context`'s camera), dvr at 0.5 voxel,
// empty-space skipping off ÷ on, side by side in one run. Skipping must not
// change the image: the RMSE between the two is reported beside the times.
#include <cstdio>

#include "BenchContext.hpp"
#include "scene/Phantoms.hpp"
#include "scene/Shell.hpp"

namespace thinvol::bench {

Result<void> runContextEss(BenchContext& ctx, nlohmann::json& out) {
  if (!ctx.gpu) return {};
  auto scene = loadGpuScene(*ctx.gpu, "scroll");
  if (!scene) return scene.error();
  const Phantom* ph = &scene->phantom;
  const int side = ctx.sizes.table1Side;
  Camera cam = contextCamera(ph->volume, side, side * 3 / 4);
  RenderParams p;
  p.mode = RenderMode::Dvr;
  p.tfMin = ph->meta.tfMin;
  p.tfMax = ph->meta.tfMax;
  p.stepVoxels = 0.5;
  RenderParams on = p, off = p;
  off.emptySpaceSkipping = false;
  on.emptySpaceSkipping = true;
  auto pair = timeRenderPair(
      *ctx.gpu, [&](gpu::GpuRenderStats* s) { return ctx.gpu->renderClassical(cam, off, s); },
      [&](gpu::GpuRenderStats* s) { return ctx.gpu->renderClassical(cam, on, s); },
      ctx.sizes.warmup, ctx.sizes.repeats);
  if (!pair) return pair.error();
  const Timing t[2] = {std::move(pair->first), std::move(pair->second)};
  const std::optional<double> ratio = gpuRatio(t[0].gpuMs, t[1].gpuMs);
  out["ess_context_detail"] = {{"off_gpu_ms", t[0].gpuMs},
                               {"on_gpu_ms", t[1].gpuMs},
                               {"off_frame_ms", t[0].frameMs},
                               {"on_frame_ms", t[1].frameMs},
                               {"ratio", ratio ? nlohmann::json(*ratio) : nlohmann::json()},
                               {"image_rmse", compareImages(t[0].image, t[1].image).rmse},
                               {"width", cam.width},
                               {"height", cam.height}};
  // Skipping that changed the picture would not be a speed-up of the same render.
  std::string text = "not taken: skipping changed the picture";
  if (out["ess_context_detail"]["image_rmse"].get<double>() <= 1e-3)
    text = putGpuRatio(out, "ess_speedup_context", ratio);
  char line[200];
  std::snprintf(line, sizeof line, "ess_speedup_context: off %.2f ms, on %.2f ms, ratio %s",
                t[0].gpuMs, t[1].gpuMs, text.c_str());
  ctx.log(line);
  return {};
}

}  // namespace thinvol::bench
