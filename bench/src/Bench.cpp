// runBench: the parts of the bench in one run on one device, in the order
// that keeps each part's GPU state its own (each uploads its own scene).
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "BenchContext.hpp"
#include "interaction/Brush.hpp"

namespace thinvol::bench {

namespace {

// The brush evaluation (issue 4: < 2 ms over 1 M vertices on one core).
void runBrush(BenchContext& ctx, nlohmann::json& out) {
  const int repeats = ctx.config.size == BenchSize::Full    ? 200
                      : ctx.config.size == BenchSize::Quick ? 50
                                                            : 10;
  out["brush"] = nlohmann::json::array();
  const std::size_t sizes[] = {10'000, 100'000, 1'000'000};
  for (std::size_t n : sizes) {
    double ms = interaction::measureBrushMilliseconds(n, repeats);
    out["brush"].push_back({{"vertices", n}, {"ms", ms}});
    if (n == 1'000'000) out["ratios"]["brush_ms_1M"] = ms;
    char line[120];
    std::snprintf(line, sizeof line, "brush: %zu vertices: %.4f ms (median of %d)", n, ms, repeats);
    ctx.log(line);
  }
}

}  // namespace

const std::vector<std::string>& benchPartNames() {
  static const std::vector<std::string> names = {
      "sweeps",      "thin_over_plain", "views",   "external", "miniature",
      "ess_context", "stability",       "scaling", "brush",    "streaming"};
  return names;
}

Result<BenchReport> runBench(const BenchConfig& config) {
  for (const std::string& part : config.parts)
    if (std::find(benchPartNames().begin(), benchPartNames().end(), part) ==
        benchPartNames().end()) {
      std::string known;
      for (const std::string& n : benchPartNames()) known += (known.empty() ? "" : ", ") + n;
      return badInput("--part", "unknown part " + part + " (known: " + known + ")");
    }
  auto selected = [&](const char* name) {
    return config.parts.empty() ||
           std::find(config.parts.begin(), config.parts.end(), name) != config.parts.end();
  };
  BenchContext ctx;
  ctx.config = config;
  ctx.sizes = sizesFor(config);
  BenchReport report;
  nlohmann::json& out = report.json;
  out["ratios"] = nlohmann::json::object();
  const char* sizeName = config.size == BenchSize::Full    ? "full"
                         : config.size == BenchSize::Quick ? "quick"
                                                           : "tiny";
  out["size"] = sizeName;
  auto start = std::chrono::steady_clock::now();

  gpu::RendererOptions ro;
  ro.device.deviceIndex = config.device;
  ro.timestamps = config.gpuTimestamps;
  auto renderer = gpu::Renderer::create(ro);
  std::unique_ptr<gpu::Renderer> owner;
  if (renderer) {
    owner = std::move(*renderer);
    ctx.gpu = owner.get();
    out["device"] = owner->deviceName();
  } else {
    // A wrong --device is the user's error; no device at all leaves the CPU parts.
    if (renderer.error().code != ErrorCode::Unsupported) return renderer.error();
    out["device"] = "none";
    out["gpu_unavailable"] = renderer.error().message();
    ctx.log("no Vulkan device (" + renderer.error().message() + "): CPU parts only");
  }
  auto phase = [&](const char* name, auto&& run) -> Result<void> {
    if (!selected(name)) return {};
    auto t0 = std::chrono::steady_clock::now();
    ctx.log(std::string(name) + " ...");
    TV_TRY(run());
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out["seconds"][name] = s;
    char line[80];
    std::snprintf(line, sizeof line, "%s: %.1f s", name, s);
    ctx.log(line);
    return {};
  };
  TV_TRY(phase("sweeps", [&] { return runSweeps(ctx, out, report.sweepsCsv); }));
  TV_TRY(phase("thin_over_plain", [&] { return runPlainRatio(ctx, out); }));
  TV_TRY(phase("views", [&] { return runViewsRatios(ctx, out); }));
  TV_TRY(phase("external", [&] { return runExternalRatios(ctx, out); }));
  TV_TRY(phase("miniature", [&] { return runMiniatureRatios(ctx, out); }));
  TV_TRY(phase("ess_context", [&] { return runContextEss(ctx, out); }));
  TV_TRY(phase("stability", [&] { return runStability(ctx, out); }));
  TV_TRY(phase("scaling", [&] { return runScaling(ctx, out); }));
  TV_TRY(phase("brush", [&]() -> Result<void> {
    runBrush(ctx, out);
    return {};
  }));
  TV_TRY(phase("streaming", [&] { return runStreaming(ctx, out); }));
  // The ratios this build cannot measure, each with the reason.
  const std::pair<const char*, const char*> missing[] = {
      {"ess_speedup_context", ctx.gpu
                                  ? "skipping changed the picture (ess_context_detail has the RMSE)"
                                  : "no Vulkan device"},
      {"preintegration_step_gain",
       ctx.gpu ? "no swept step of pre-integrated dvr reaches post-classification's error at "
                 "0.5 voxel on the scroll (preintegration.step_gain_per_scene)"
               : "no Vulkan device"},
      {"multiview_over_two_pass", "no Vulkan device"},
      {"unchanged_frame_renders", "no Vulkan device"},
      {"thin_over_plain", "no Vulkan device"},
      {"external_over_offscreen", "no Vulkan device"},
      {"two_view_over_two_frames", "no Vulkan device"},
      {"miniature_over_thin", "no Vulkan device"},
      {"miniature_offscreen_over_thin", "no Vulkan device"},
  };
  if (!config.parts.empty()) out["parts"] = config.parts;
  for (const auto& [name, why] : missing) {
    if (!config.parts.empty()) break;  // only a whole run says what it could not measure
    const bool said =
        out.contains("ratios_not_measured") && out["ratios_not_measured"].contains(name);
    if (!out["ratios"].contains(name) && !said) out["ratios_not_measured"][name] = why;
  }
  if (ctx.gpu) {
    out["validation"] = {{"warnings", ctx.gpu->instance().warningCount()},
                         {"errors", ctx.gpu->instance().errorCount()}};
  }
  out["seconds"]["total"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace thinvol::bench
