// thinvol render: a headless render to PNG (thin view, or --context for the
// classical view).
#include <chrono>
#include <cstdio>

#include "Commands.hpp"
#include "Progress.hpp"
#include "SceneInputs.hpp"
#include "ViewOptions.hpp"
#include "scene/CpuRenderer.hpp"

namespace thinvol::app {

namespace {

struct RenderOptions {
  SceneInputOptions inputs;
  ViewOptions view;
  std::string out;
  bool cpu = false;
  bool timing = false;
  bool opaque = false;
  int threads = 0;
};

// Renders a loaded scene with resolved settings; shared by `render` and the main job.
Result<int> renderToFile(LoadedScene& scene, const ResolvedView& view, const std::string& out,
                         int threads, bool timing, bool opaque, const GlobalOptions& g) {
  Shell shell = Shell::build(std::move(scene.mesh), view.front, view.back);
  CpuRenderOptions ro;
  ro.threads = threads;
  Progress progress("render", g.quiet);
  ro.progress = [&](double f) { progress.update(f); };
  CpuRenderStats stats;
  auto t0 = std::chrono::steady_clock::now();
  ImageRGBA image =
      view.context ? renderClassicalCpu(scene.volume, &shell, view.camera, view.params, ro, &stats)
                   : renderThinCpu(scene.volume, shell, view.camera, view.params, ro, &stats);
  double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();
  // rgb is premultiplied, i.e. already composited over black: opaque output
  // only sets alpha, for viewers that show transparency as white.
  if (opaque)
    for (auto& px : image.pixels) px.a = 1.0f;
  TV_TRY(writePng(out, image));
  if (timing)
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
                "Use the double-precision CPU reference renderer (currently the only renderer)");
  cmd->add_flag("--timing", o->timing, "Print the render time");
  cmd->add_flag("--opaque", o->opaque,
                "Write the image composited over black, without transparency");
  cmd->add_option("--threads", o->threads, "CPU threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  return [o, &g]() -> Result<int> {
    auto scene = loadScene(o->inputs);
    if (!scene.ok()) return scene.error();
    for (const auto& w : scene->warnings)
      if (!g.quiet) std::fprintf(stderr, "warning: %s\n", w.c_str());
    auto view = resolveView(o->view, *scene);
    if (!view.ok()) return view.error();
    return renderToFile(*scene, *view, o->out, o->threads, o->timing, o->opaque, g);
  };
}

Result<int> runMainJob(const GlobalOptions& g) {
  // XR and the desktop window are not part of this build yet: the main job
  // is the headless render of the demo scroll, unrolled.
  const char* out = "thinvol-demo.png";
  if (!g.quiet)
    std::fprintf(stderr,
                 "thinvol: no XR or desktop mode in this build; rendering the built-in scroll demo "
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
