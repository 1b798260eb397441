// thinvol render: a headless render to PNG (thin view, or --context for the
// classical view; --stereo for a left/right pair).
#include <chrono>
#include <limits>
#include <cstdio>
#include <optional>
#include <vector>

#include "Commands.hpp"
#include "Progress.hpp"
#include "SceneInputs.hpp"
#include "Streaming.hpp"
#include "ViewOptions.hpp"
#include "renderer/Renderer.hpp"
#include "scene/Annotation.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol::app {

namespace {

struct RenderOptions {
  SceneInputOptions inputs;
  ViewOptions view;
  StreamingOptions streaming;
  std::string out;
  bool cpu = false;
  int device = -1;
  bool timing = false;
  bool opaque = false;
  int threads = 0;
  bool stereo = false;
  double ipd = 63.0;  // mm, as the scene
  bool noMultiview = false;
  bool requireGpu = false;
};

struct Backend {
  bool cpu = false;       // --cpu: the double-precision reference
  int device = -1;        // --device N; -1: the best available
  bool multiview = true;  // --no-multiview: a stereo pair as one render pass per eye
  StreamingOptions streaming;
  std::uint64_t maxMemory = 0;  // the CPU's budget for a streamed volume's box
  bool requireGpu = false;      // --require-gpu: no CPU fallback
};

using Images = std::vector<ImageRGBA>;

// --stereo: the eyes at ∓ipd/2 along the camera's right vector, both moved
// with their target (parallel view axes); else the one camera.
std::vector<Camera> viewCameras(const Camera& camera, std::optional<double> ipd) {
  if (!ipd) return {camera};
  return {camera.shifted(-0.5 * *ipd), camera.shifted(0.5 * *ipd)};
}

// A streamed volume: reads and uploads the view's bricks, until all are
// resident or --max-wait passed (then warns what share is drawn coarser).
Result<void> waitForBricks(gpu::VolumeStreamer& streamer, double maxWait, bool quiet) {
  Progress progress("stream", quiet);
  const auto t0 = std::chrono::steady_clock::now();
  auto done = streamer.waitComplete(
      maxWait, [&](const gpu::StreamProgress& p) { progress.update(p.residentFraction()); });
  if (!done) return done.error();
  progress.finish();
  const gpu::StreamProgress p = streamer.progress();
  if (!quiet)
    std::fprintf(stderr, "streamed %s of chunks in %.2f s: %llu of %llu bricks resident%s\n",
                 byteText(p.bytesRead).c_str(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                 (unsigned long long)p.resident, (unsigned long long)p.wanted,
                 *done ? "" : " (--max-wait passed: the rest is drawn from coarser levels)");
  return {};
}

// The CPU reference on a streamed volume: the box of level 0 around the
// view's bricks, read into memory (within --max-memory), placed where it
// lies; samples never reach outside it (Residency's sets are conservative).
Result<Volume> streamedRegionVolume(const LoadedScene& scene, const Shell& shell,
                                    const ResolvedView& view, std::uint64_t maxBytes) {
  VolumeSource& src = *scene.source;
  gpu::StreamerOptions so;
  auto plan = gpu::VolumeStreamer::planRegion(src, streamRegion(shell, view.params, view.context),
                                              so, ~VkDeviceSize(0));
  if (!plan) return plan.error();
  const BrickSet& set = plan->drawn;
  const SourceLevel& l0 = src.level(0);
  if (view.context && !view.params.crop)
    return src.readBoxVolume(0, glm::ivec3(0), l0.dims, maxBytes);
  if (set.empty()) return src.readBoxVolume(0, glm::ivec3(0), glm::min(l0.dims, glm::ivec3(2)), maxBytes);
  glm::ivec3 lo(std::numeric_limits<int>::max()), hi(0);
  for (std::uint64_t k : set.keys()) {
    const glm::ivec3 b = set.brick(k);
    lo = glm::min(lo, set.voxelLo(b));
    hi = glm::max(hi, set.voxelHi(b));
  }
  return src.readBoxVolume(0, lo, hi, maxBytes);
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
    if (backend.requireGpu) return Error{ErrorCode::BadInput, e.where, e.what + " (--require-gpu)"};
    if (!g.quiet)
      std::fprintf(stderr, "warning: %s; using the CPU reference renderer (--cpu)\n",
                   e.message().c_str());
    return std::optional<Images>();
  };
  if (!renderer) return fallBack(renderer.error());
  std::unique_ptr<gpu::VolumeStreamer> streamer;
  if (scene.source) {
    auto so = streamerOptions(backend.streaming);
    if (!so) return so.error();
    auto s = gpu::VolumeStreamer::create(**renderer, *scene.source,
                                         streamRegion(shell, view.params, view.context), *so);
    if (!s) return fallBack(s.error());
    streamer = std::move(*s);
    if (!g.quiet) printStreamPlan(streamer->plan(), *scene.source, so->brickSize);
  } else if (auto r = (*renderer)->setVolume(scene.volume); !r) {
    return fallBack(r.error());
  }
  if (auto r = (*renderer)->setShell(shell); !r) return fallBack(r.error());
  if (streamer) TV_TRY(waitForBricks(*streamer, backend.streaming.maxWait, g.quiet));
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
    if (scene.source) {  // the CPU reads the view's box of the stream
      auto region = streamedRegionVolume(scene, shell, view, backend.maxMemory);
      if (!region) return region.error();
      scene.volume = std::move(*region);
    }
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
    if (view.annotate) drawAnnotation(image, annotateThinView(shell, cameras[i]));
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
  addStreamingOptions(*cmd, o->streaming, true);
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
  cmd->add_flag("--require-gpu", o->requireGpu,
                "Fail instead of falling back to the CPU reference when the GPU cannot render "
                "(tests, benchmarks)");
  cmd->add_flag("--no-multiview", o->noMultiview,
                "Stereo on the GPU: one render pass per eye instead of multiview (to compare)");
  return [o, &g, cmd]() -> Result<int> {
    if (!o->stereo && cmd->count("--ipd") > 0)
      return badInput("--ipd", "sets the eye separation of --stereo; add --stereo");
    if (!o->stereo && o->noMultiview)
      return badInput("--no-multiview", "changes how --stereo renders; add --stereo");
    if (o->cpu && o->requireGpu) return badInput("--require-gpu", "contradicts --cpu");
    for (const std::string& path : outputPaths(o->out, o->stereo ? 2 : 1))
      TV_TRY(checkPngOutput(path, "--out"));
    o->inputs.quiet = g.quiet;
    o->inputs.streaming = o->streaming.mode;
    if (o->streaming.maxWait >= 0 && o->cpu)
      return badInput("--max-wait", "applies to the GPU's streaming; the CPU reads the view's box");
    auto scene = loadScene(o->inputs);
    if (!scene.ok()) return scene.error();
    for (const auto& w : scene->warnings)
      if (!g.quiet) std::fprintf(stderr, "warning: %s\n", w.c_str());
    auto view = resolveView(o->view, *scene);
    if (!view.ok()) return view.error();
    std::uint64_t maxMemory = defaultMemoryBudget();
    if (!o->inputs.maxMemory.empty()) maxMemory = parseByteSize(o->inputs.maxMemory).value_or(0);
    return renderToFile(*scene, *view, o->out, o->threads, o->timing, o->opaque, g,
                        Backend{o->cpu, o->device, !o->noMultiview, o->streaming, maxMemory,
                                o->requireGpu},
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
