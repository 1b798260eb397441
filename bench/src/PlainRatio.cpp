// thin_over_plain (issue 6 item 2): the thin pass against a plain ray-cast
// taking the same samples per pixel. The scene is a flat sheet (M_curv =
// M_flat moved into the volume, so every C_p is the identity and r = r̄) in
// the synthetic sheet volume, seen along -z by an orthographic camera that
// frames it exactly. The plain ray-cast is the classical pass with the same
// camera, no surface, cropped to the slab [z_c - front, z_c + back] over the
// sheet's footprint: every ray marches the same segment with the same step,
// n = ⌈(front + back)/h⌉ samples, as the thin pass's rays do. What remains
// in the ratio is the thin pass's own cost: rasterising M_flat, the
// per-fragment frame and ray transform, against the classical pass's
// full-screen triangle and box clipping.
#include <cstdio>

#include "BenchContext.hpp"
#include "scene/Shell.hpp"

namespace thinvol::bench {

Result<void> runPlainRatio(BenchContext& ctx, nlohmann::json& out) {
  if (!ctx.gpu) return {};
  const glm::ivec3 dims(128, 128, 64);
  Volume volume = syntheticSheetVolume(dims);
  const double zc = 0.5 * (dims.z - 1), half = 4.0;  // slab: 8 voxels
  const double x0 = 2.0, y0 = 2.0, w = dims.x - 5.0, h = dims.y - 5.0;
  TV_TRY(ctx.gpu->setVolume(volume));
  const int side = ctx.sizes.table1Side;

  nlohmann::json detail = nlohmann::json::array();
  // The headline: dvr, 64 samples per pixel (the paper's Table 1 uses 30-80),
  // a 32 x 32-cell sheet (2048 faces). The other rows show where the cost is:
  // fewer samples, and a 2-face sheet (no rasterisation cost to speak of).
  for (int cells : {32, 1}) {
    MeshPair mesh = gridSheet(cells, cells, w, h,
                              [&](double u, double v) { return glm::dvec3(x0 + u, y0 + v, zc); });
    Shell shell = Shell::build(mesh, half, half);
    TV_TRY(ctx.gpu->setShell(shell));
    glm::dvec3 lo, hi;
    shell.flatBounds(lo, hi);
    Camera thinCam = Camera::fit(lo, hi, side, Camera::fitHeight(lo, hi, side));
    Camera plainCam = thinCam;
    plainCam.target = glm::dvec3(x0 + 0.5 * w, y0 + 0.5 * h, zc);
    plainCam.eye = plainCam.target + glm::dvec3(0.0, 0.0, 100.0);
    for (double step : {0.125, 0.5})
      for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip}) {
        RenderParams p;
        p.mode = mode;
        p.tfMin = 40.0;
        p.tfMax = 2000.0;  // translucent: no early termination in either pass
        p.stepVoxels = step;
        RenderParams pc = p;
        pc.drawSurface = false;
        pc.crop = Box{{x0, y0, zc - half}, {x0 + w, y0 + h, zc + half}};
        auto pair = timeRenderPair(
            *ctx.gpu, [&](gpu::GpuRenderStats* s) { return ctx.gpu->renderThin(thinCam, p, s); },
            [&](gpu::GpuRenderStats* s) { return ctx.gpu->renderClassical(plainCam, pc, s); },
            ctx.sizes.warmup, ctx.sizes.repeats);
        if (!pair) return pair.error();
        const Timing& thin = pair->first;
        const Timing& plain = pair->second;
        double rmse = compareImages(thin.image, plain.image).rmse;
        const std::optional<double> ratio = gpuRatio(thin.gpuMs, plain.gpuMs);
        std::string m(toString(mode));
        const double samples = 2.0 * half / step;
        detail.push_back({{"mode", m},
                          {"faces", shell.mesh.faces.size()},
                          {"samples_per_pixel", samples},
                          {"thin_gpu_ms", thin.gpuMs},
                          {"plain_gpu_ms", plain.gpuMs},
                          {"thin_frame_ms", thin.frameMs},
                          {"plain_frame_ms", plain.frameMs},
                          {"ratio", ratio ? nlohmann::json(*ratio) : nlohmann::json()},
                          {"image_rmse", rmse},
                          {"width", thinCam.width},
                          {"height", thinCam.height}});
        nlohmann::json scratch;
        const std::string text =
            mode == RenderMode::Dvr && cells == 32 && step == 0.125
                ? putGpuRatio(out, "thin_over_plain", ratio)
                : putGpuRatio(scratch, "thin_over_plain", ratio);
        char line[240];
        std::snprintf(line, sizeof line,
                      "thin_over_plain %s, %zu faces, %g samples: thin %.2f ms, plain %.2f ms, "
                      "ratio %s",
                      m.c_str(), shell.mesh.faces.size(), samples, thin.gpuMs, plain.gpuMs,
                      text.c_str());
        ctx.log(line);
      }
  }
  out["thin_over_plain_detail"] = detail;
  return {};
}

}  // namespace thinvol::bench
