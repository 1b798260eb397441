// thinvol render: a headless render to PNG (thin view, or --context for the
// classical view; --stereo for a left/right pair).
#include <chrono>
#include <cstdio>
#include <optional>
#include <vector>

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
  bool stereo = false;
  double ipd = 63.0;  // mm, as the scene
  bool noMultiview = false;
};

struct Backend {
  bool cpu = false;       // --cpu: the double-precision reference
  int device = -1;        // --device N; -1: the best available
  bool multiview = true;  // --no-multiview: a stereo pair as one render pass per eye
};

using Images = std::vector<ImageRGBA>;

// --stereo: the eyes at ∓ipd/2 along the camera's right vector, both moved
// with their target (parallel view axes); else the one camera.
std::vector<Camera> viewCameras(const Camera& camera, std::optional<double> ipd) {
  if (!ipd) return {camera};
  return {camera.shifted(-0.5 * *ipd), camera.shifted(0.5 * *ipd)};
}

// The thin view (or with --context the classical view) on the GPU, every
// view in one frame (a stereo pair: one multiview pass). An empty result (no
// error) means "use the CPU": no Vulkan device, or a volume the GPU cannot
// hold yet; both warn once.
Result<std::optional<Images>> renderGpu(const LoadedScene& scene, const Shell& shell,
                                        const ResolvedView& view,
                                        const std::vector<Camera>& cameras, const Backend& backend,
                                        bool timing, const GlobalOptions& g) {
  gpu::RendererOptions ro;
  ro.device.deviceIndex = backend.device;
  auto renderer = gpu::Renderer::create(ro);
  auto fallBack = [&](const Error& e) -> Result<std::optional<Images>> {
    if (e.code != ErrorCode::Unsupported) return e;  // a wrong --device is the user's error
    if (!g.quiet)
      std::fprintf(stderr, "warning: %s; using the CPU reference renderer (--cpu)\n",
                   e.message().c_str());
    return std::optional<Images>();
  };
  if (!renderer) return fallBack(renderer.error());
  if (auto r = (*renderer)->setVolume(scene.volume); !r) return fallBack(r.error());
  if (auto r = (*renderer)->setShell(shell); !r) return fallBack(r.error());
  gpu::FrameStats stats;
  const gpu::Frame frame{view.context ? gpu::FrameKind::Classical : gpu::FrameKind::Thin, cameras,
                         view.params, backend.multiview};
  auto images = (*renderer)->renderViews(frame, &stats);
  if (!images) return fallBack(images.error());
  if (timing) {
    const Camera& c = cameras.front();
    if (stats.gpuMs >= 0.0)
      std::printf("render: %.2f ms GPU time (%s, %d x %d%s)\n", stats.gpuMs,
                  (*renderer)->deviceName().c_str(), c.width, c.height,
                  cameras.size() < 2  ? ""
                  : backend.multiview ? ", both eyes, multiview"
                                      : ", both eyes, a render pass each");
    else
      std::printf("render: no GPU timestamps on %s\n", (*renderer)->deviceName().c_str());
  }
  return std::optional<Images>(std::move(*images));
}

// --stereo writes <out>_left.png and <out>_right.png (a trailing .png of
// --out is dropped first).
std::vector<std::string> outputPaths(const std::string& out, std::size_t views) {
  if (views == 1) return {out};
  std::string base = out;
  if (base.size() > 4 && base.compare(base.size() - 4, 4, ".png") == 0)
    base.resize(base.size() - 4);
  return {base + "_left.png", base + "_right.png"};
}

// Renders a loaded scene with resolved settings; shared by `render` and the main job.
Result<int> renderToFile(LoadedScene& scene, const ResolvedView& view, const std::string& out,
                         int threads, bool timing, bool opaque, const GlobalOptions& g,
                         const Backend& backend = {}, std::optional<double> ipd = {}) {
  Shell shell = Shell::build(std::move(scene.mesh), view.front, view.back);
  applyShellOptions(shell, view, g.quiet);
  CpuRenderOptions ro;
  ro.threads = threads;
  Progress progress("render", g.quiet);
  ro.progress = [&](double f) { progress.update(f); };
  CpuRenderStats stats;
  const std::vector<Camera> cameras = viewCameras(view.camera, ipd);
  // Both views run on the GPU unless --cpu.
  std::optional<Images> gpuImages;
  if (!backend.cpu) {
    auto r = renderGpu(scene, shell, view, cameras, backend, timing, g);
    if (!r) return r.error();
    gpuImages = std::move(*r);
  }
  const bool onGpu = gpuImages.has_value();
  auto t0 = std::chrono::steady_clock::now();
  Images images;
  if (onGpu) {
    images = std::move(*gpuImages);
  } else {
    for (const Camera& c : cameras)
      images.push_back(view.context
                           ? renderClassicalCpu(scene.volume, &shell, c, view.params, ro, &stats)
                           : renderThinCpu(scene.volume, shell, c, view.params, ro, &stats));
  }
  double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();
  const std::vector<std::string> paths = outputPaths(out, images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    ImageRGBA& image = images[i];
    // rgb is premultiplied, i.e. already composited over black: opaque output
    // only sets alpha, for viewers that show transparency as white.
    if (opaque)
      for (auto& px : image.pixels) px.a = 1.0f;
    TV_TRY(writePng(paths[i], image));
  }
  const ImageRGBA& image = images.front();
  if (timing && !onGpu)
    std::printf("render: %.1f ms (CPU reference, %d x %d%s, %llu samples)\n", ms, image.width,
                image.height, images.size() > 1 ? ", both eyes" : "",
                static_cast<unsigned long long>(stats.samples));
  if (stats.nonFinite > 0)
    std::fprintf(stderr, "warning: %llu pixels were non-finite and written as transparent\n",
                 static_cast<unsigned long long>(stats.nonFinite));
  if (!g.quiet)
    for (const std::string& p : paths)
      std::fprintf(stderr, "wrote %s (%d x %d)\n", p.c_str(), image.width, image.height);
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
  cmd->add_flag("--stereo", o->stereo,
                "Render a stereo pair to <out>_left.png and <out>_right.png (GPU: one multiview "
                "pass)");
  cmd->add_option("--ipd", o->ipd,
                  "Stereo eye separation in mm (the scene's unit), along the camera's right "
                  "vector, parallel axes")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--no-multiview", o->noMultiview,
                "Stereo on the GPU: one render pass per eye instead of multiview (to compare)");
  return [o, &g, cmd]() -> Result<int> {
    if (!o->stereo && cmd->count("--ipd") > 0)
      return badInput("--ipd", "sets the eye separation of --stereo; add --stereo");
    if (!o->stereo && o->noMultiview)
      return badInput("--no-multiview", "changes how --stereo renders; add --stereo");
    o->inputs.quiet = g.quiet;
    auto scene = loadScene(o->inputs);
    if (!scene.ok()) return scene.error();
    for (const auto& w : scene->warnings)
      if (!g.quiet) std::fprintf(stderr, "warning: %s\n", w.c_str());
    auto view = resolveView(o->view, *scene);
    if (!view.ok()) return view.error();
    return renderToFile(*scene, *view, o->out, o->threads, o->timing, o->opaque, g,
                        Backend{o->cpu, o->device, !o->noMultiview},
                        o->stereo ? std::optional<double>(o->ipd) : std::nullopt);
  };
}

Result<int> renderDemoHeadless(const GlobalOptions& g) {
  // The main job's last resort (no XR runtime, no display): the headless
  // render of the demo scroll, unrolled.
  const char* out = "thinvol-demo.png";
  if (!g.quiet)
    std::fprintf(stderr,
                 "thinvol: no XR runtime and no usable display; rendering the built-in scroll demo "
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
