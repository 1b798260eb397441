// Run time against error (issue 6 item 1): per phantom × mode × step ×
// pre-integration × empty-space skipping, the GPU time (timestamps), the
// frame time (wall of the render call), RMSE/PSNR against the CPU reference
// at 1/16 voxel and IoU against the phantom's truth mask.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "BenchContext.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/Phantoms.hpp"
#include "scene/Shell.hpp"

namespace thinvol::bench {

namespace {

constexpr double kSteps[] = {2.0, 1.0, 0.5, 0.25, 0.125};
// Pre-integrated dvr also at coarser steps, for preintegration_step_gain.
constexpr double kExtraPreintegratedSteps[] = {8.0, 4.0};
constexpr double kReferenceStep = 1.0 / 16.0;

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

std::string csvNumber(const nlohmann::json& v) {
  if (v.is_null()) return "";
  return fmt("%.6g", v.get<double>());
}

// The step at which pre-integration's RMSE first exceeds `target` (log-log
// interpolation between the sweep's steps), or null when it never meets it.
nlohmann::json stepMatching(std::vector<std::pair<double, double>> stepRmse, double target) {
  std::sort(stepRmse.begin(), stepRmse.end());
  if (stepRmse.empty() || stepRmse.front().second > target) return nullptr;
  for (std::size_t i = 1; i < stepRmse.size(); ++i) {
    auto [s0, e0] = stepRmse[i - 1];
    auto [s1, e1] = stepRmse[i];
    if (e1 <= target) continue;
    if (!(e0 > 0.0) || !(e1 > e0)) return s0;
    double f = (std::log(target) - std::log(e0)) / (std::log(e1) - std::log(e0));
    return std::exp(std::log(s0) + f * (std::log(s1) - std::log(s0)));
  }
  return stepRmse.back().first;  // meets it at every step measured: a lower bound
}

}  // namespace

Result<void> runSweeps(BenchContext& ctx, nlohmann::json& out, std::string& csv) {
  out["sweeps"] = nlohmann::json::array();
  csv = "scene,mode,step_voxels,preintegrated,ess,gpu_ms,frame_ms,rmse,psnr,iou\n";
  if (!ctx.gpu) return {};
  nlohmann::json gain = nlohmann::json::object();
  bool preintegrationDiffers = false;
  for (const std::string& name : ctx.sizes.phantoms) {
    auto ph = makePhantom(name);
    if (!ph) return ph.error();
    Shell shell = Shell::build(ph->mesh, ph->meta.front, ph->meta.back);
    TV_TRY(ctx.gpu->setVolume(ph->volume));
    TV_TRY(ctx.gpu->setShell(shell));
    Camera camera = fitCameraForPixels(shell.mesh, ctx.sizes.sweepPixels);
    ImageGray8 truth = downsampleMask(ph->truth, camera.width, camera.height);
    RenderParams base;
    base.tfMin = ph->meta.tfMin;
    base.tfMax = ph->meta.tfMax;
    base.iso = ph->meta.iso;
    // dvr at 0.5 voxel without pre-integration, per phantom: the gain's target.
    double postRmseHalf = -1.0;
    std::map<bool, std::vector<std::pair<double, double>>> preRmse;  // ess -> (step, rmse)
    for (RenderMode mode : ctx.sizes.modes) {
      for (bool pre : {false, true}) {
        if (pre && mode != RenderMode::Dvr) continue;  // pre-integration is a dvr feature
        RenderParams p = base;
        p.mode = mode;
        p.preintegrated = pre;
        p.stepVoxels = kReferenceStep;
        auto t0 = std::chrono::steady_clock::now();
        CpuRenderOptions cro;
        ImageRGBA reference = renderThinCpu(ph->volume, shell, camera, p, cro);
        double refMs =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        ctx.log("sweep " + name + " " + std::string(toString(mode)) +
                (pre ? " preintegrated" : "") + ": reference " + fmt("%.0f", refMs) + " ms, " +
                std::to_string(camera.width) + "x" + std::to_string(camera.height));
        std::vector<double> steps(std::begin(kSteps), std::end(kSteps));
        if (pre && ctx.sizes.preintegratedExtraSteps)
          steps.insert(steps.begin(), std::begin(kExtraPreintegratedSteps),
                       std::end(kExtraPreintegratedSteps));
        for (bool ess : {false, true}) {
          for (double step : steps) {
            if (ess && !ctx.sizes.essEveryStep && step != 0.5) continue;
            p.stepVoxels = step;
            p.emptySpaceSkipping = ess;
            auto t = timeRender(
                *ctx.gpu, [&](gpu::GpuRenderStats* s) { return ctx.gpu->renderThin(camera, p, s); },
                ctx.sizes.warmup, ctx.sizes.repeats);
            if (!t) return t.error();
            double rmse = compareImages(t->image, reference).rmse;
            double iou = renderIou(t->image, truth);
            nlohmann::json row = {{"scene", name},
                                  {"mode", std::string(toString(mode))},
                                  {"step_voxels", step},
                                  {"preintegrated", pre},
                                  {"ess", ess},
                                  {"gpu_ms", t->gpuMs},
                                  {"frame_ms", t->frameMs},
                                  {"rmse", rmse},
                                  {"psnr", psnrOf(rmse)},
                                  {"iou", iou},
                                  {"width", camera.width},
                                  {"height", camera.height}};
            out["sweeps"].push_back(row);
            csv += name + "," + row["mode"].get<std::string>() + "," + fmt("%g", step) + "," +
                   (pre ? "1" : "0") + "," + (ess ? "1" : "0") + "," + fmt("%.4f", t->gpuMs) + "," +
                   fmt("%.4f", t->frameMs) + "," + fmt("%.6g", rmse) + "," +
                   csvNumber(row["psnr"]) + "," + fmt("%.6g", iou) + "\n";
            if (mode == RenderMode::Dvr && !pre && step == 0.5 && !ess) postRmseHalf = rmse;
            if (pre) preRmse[ess].push_back({step, rmse});
          }
        }
      }
    }
    // Pre-integration that changes nothing is not implemented (yet): no gain.
    for (const auto& row : out["sweeps"])
      if (row["scene"] == name && row["mode"] == "dvr" && row["preintegrated"] == true)
        for (const auto& other : out["sweeps"])
          if (other["scene"] == name && other["mode"] == "dvr" && other["preintegrated"] == false &&
              other["ess"] == row["ess"] && other["step_voxels"] == row["step_voxels"] &&
              other["rmse"] != row["rmse"])
            preintegrationDiffers = true;
    nlohmann::json s = stepMatching(preRmse[false], postRmseHalf);
    gain[name] = s.is_null() ? nlohmann::json(nullptr) : nlohmann::json(s.get<double>() / 0.5);
  }
  out["preintegration"] = {{"implemented", preintegrationDiffers}, {"step_gain_per_scene", gain}};
  if (preintegrationDiffers && !gain["scroll"].is_null())
    out["ratios"]["preintegration_step_gain"] = gain["scroll"];
  return {};
}

}  // namespace thinvol::bench
