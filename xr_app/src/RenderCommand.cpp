// thinvol render: a headless render to PNG (thin view, or --context for the
// classical view).
#include <chrono>
#include <cstdio>
#include <optional>

#include "Commands.hpp"
#include "Progress.hpp"
#include "SceneInputs.hpp"
#include "ViewOptions.hpp"
#include "renderer/Renderer.hpp"
#include "scene/CpuRenderer.hpp"

namespace thinvol::app {

namespace {

struct RenderOptions {
  SceneInputOptions inputs;
  ViewOptions view;
  std::string out;
  bool cpu = false;
  int device = -1;
  bool timing = false;
  bool opaque = false;
  int threads = 0;
};

struct Backend {
  bool cpu = false;  // --cpu: the double-precision reference
  int device = -1;   // --device N; -1: the best available
};

// The thin view (or with --context the classical view) on the GPU. An empty
// result (no error) means "use the CPU": no Vulkan device, or a volume the
// GPU cannot hold yet; both warn once.
Result<std::optional<ImageRGBA>> renderGpu(const LoadedScene& scene, const Shell& shell,
                                           const ResolvedView& view, const Backend& backend,
                                           bool timing, const GlobalOptions& g) {
  gpu::RendererOptions ro;
  ro.device.deviceIndex = backend.device;
  auto renderer = gpu::Renderer::create(ro);
  auto fallBack = [&](const Error& e) -> Result<std::optional<ImageRGBA>> {
    if (e.code != ErrorCode::Unsupported) return e;  // a wrong --device is the user's error
    if (!g.quiet)
      std::fprintf(stderr, "warning: %s; using the CPU reference renderer (--cpu)\n",
                   e.message().c_str());
    return std::optional<ImageRGBA>();
  };
  if (!renderer) return fallBack(renderer.error());
  if (auto r = (*renderer)->setVolume(scene.volume); !r) return fallBack(r.error());
  if (auto r = (*renderer)->setShell(shell); !r) return fallBack(r.error());
  gpu::GpuRenderStats stats;
  auto image = view.context ? (*renderer)->renderClassical(view.camera, view.params, &stats)
                            : (*renderer)->renderThin(view.camera, view.params, &stats);
  if (!image) return fallBack(image.error());
  if (timing) {
    if (stats.gpuMs >= 0.0)
      std::printf("render: %.2f ms GPU time (%s, %d x %d)\n", stats.gpuMs,
                  (*renderer)->deviceName().c_str(), image->width, image->height);
    else
      std::printf("render: no GPU timestamps on %s\n", (*renderer)->deviceName().c_str());
  }
  return std::optional<ImageRGBA>(std::move(*image));
}

// Renders a loaded scene with resolved settings; shared by `render` and the main job.
Result<int> renderToFile(LoadedScene& scene, const ResolvedView& view, const std::string& out,
                         int threads, bool timing, bool opaque, const GlobalOptions& g,
                         const Backend& backend = {}) {
  Shell shell = Shell::build(std::move(scene.mesh), view.front, view.back);
  applyShellOptions(shell, view, g.quiet);
  CpuRenderOptions ro;
  ro.threads = threads;
  Progress progress("render", g.quiet);
  ro.progress = [&](double f) { progress.update(f); };
  CpuRenderStats stats;
  // Both views run on the GPU unless --cpu.
  std::optional<ImageRGBA> gpuImage;
  if (!backend.cpu) {
    auto r = renderGpu(scene, shell, view, backend, timing, g);
    if (!r) return r.error();
    gpuImage = std::move(*r);
  }
  const bool onGpu = gpuImage.has_value();
  auto t0 = std::chrono::steady_clock::now();
  ImageRGBA image =
      onGpu ? std::move(*gpuImage)
      : view.context
          ? renderClassicalCpu(scene.volume, &shell, view.camera, view.params, ro, &stats)
          : renderThinCpu(scene.volume, shell, view.camera, view.params, ro, &stats);
  double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();
  // rgb is premultiplied, i.e. already composited over black: opaque output
  // only sets alpha, for viewers that show transparency as white.
  if (opaque)
    for (auto& px : image.pixels) px.a = 1.0f;
  TV_TRY(writePng(out, image));
  if (timing && !onGpu)
    std::printf("render: %.1f ms (CPU reference, %d x %d, %llu samples)\n", ms, image.width,
                image.height, static_cast<unsigned long long>(stats.samples));
  if (stats.nonFinite > 0)
    std::fprintf(stderr, "warning: %llu pixels were non-finite and written as transparent\n",
                 static_cast<unsigned long long>(stats.nonFinite));
  if (!g.quiet)
    std::fprintf(stderr, "wrote %s (%d x %d)\n", out.c_str(), image.width, image.height);
  return 0;
}

}  // namespace

CommandRun addRenderCommand(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render headless to a PNG file");
  addSceneInputOptions(*cmd, o->inputs);
  addViewOptions(*cmd, o->view);
  cmd->add_option("-o,--out", o->out, "Output PNG file")->required();
  cmd->add_flag("--cpu", o->cpu,
                "Use the double-precision CPU reference renderer instead of the GPU (Vulkan)");
  cmd->add_option("--device", o->device,
                  "Vulkan device index (default: a discrete GPU, else integrated, else CPU)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--timing", o->timing, "Print the render time (GPU timestamps on the GPU)");
  cmd->add_flag("--opaque", o->opaque,
                "Write the image composited over black, without transparency");
  cmd->add_option("--threads", o->threads, "CPU threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  return [o, &g]() -> Result<int> {
    o->inputs.quiet = g.quiet;
    auto scene = loadScene(o->inputs);
    if (!scene.ok()) return scene.error();
    for (const auto& w : scene->warnings)
      if (!g.quiet) std::fprintf(stderr, "warning: %s\n", w.c_str());
    auto view = resolveView(o->view, *scene);
    if (!view.ok()) return view.error();
    return renderToFile(*scene, *view, o->out, o->threads, o->timing, o->opaque, g,
                        Backend{o->cpu, o->device});
  };
}

Result<int> renderDemoHeadless(const GlobalOptions& g) {
  // The main job's last resort (no XR runtime, no display): the headless
  // render of the demo scroll, unrolled.
  const char* out = "thinvol-demo.png";
  if (!g.quiet)
    std::fprintf(stderr,
                 "thinvol: no XR runtime and no display; rendering the built-in scroll demo "
                 "headless (thin view, --fit) to %s\n",
                 out);
  SceneInputOptions in;
  in.demo = "scroll";
  auto scene = loadScene(in);
  if (!scene.ok()) return scene.error();
  ViewOptions vo;
  vo.fit = true;
  vo.size = "900";
  auto view = resolveView(vo, *scene);
  if (!view.ok()) return view.error();
  return renderToFile(*scene, *view, out, 0, false, true, g);
}

}  // namespace thinvol::app
