// thinvol desktop: the window (GLFW + Vulkan swapchain) with the panel, on a
// scene or a session; and `thinvol` without a subcommand, which picks XR, the
// window or the headless demo render.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "Commands.hpp"
#include "DesktopApp.hpp"
#include "SessionRenderOptions.hpp"
#include "SessionScene.hpp"

namespace thinvol::app {

namespace {

struct DesktopCliOptions {
  SceneInputOptions inputs;
  ViewOptions view;
  DesktopOptions desktop;
};

bool anyGiven(const CLI::App* cmd, std::initializer_list<const char*> names) {
  if (!cmd) return false;
  for (const char* n : names)
    if (cmd->count(n) > 0) return true;
  return false;
}

const std::initializer_list<const char*> kInputOptions = {
    "--demo",         "--volume",           "--curved",    "--flat",
    "--flat-from-uv", "--mesh-units",       "--mesh-space", "--dims", "--type",
    "--spacing",      "--raw-header-bytes", "--big-endian"};
const std::initializer_list<const char*> kCameraOptions = {
    "--camera", "--fit", "--eye", "--target", "--up", "--fov", "--ortho-height", "--backface"};

// A session's settings are the base; options given now override them.
void viewFromSession(ViewOptions& v, const CLI::App* cmd, const interaction::SessionSettings& s) {
  if (v.mode.empty()) v.mode = std::string(toString(s.render.mode));
  if (v.tfPreset.empty()) {
    if (!v.tfMin) v.tfMin = s.render.tfMin;
    if (!v.tfMax) v.tfMax = s.render.tfMax;
  }
  if (!v.iso) v.iso = s.render.iso;
  if (!v.step) v.step = s.render.stepVoxels;
  v.front = s.front;
  v.back = s.back;
  if (!anyGiven(cmd, {"--context"})) v.context = s.context;
  if (!anyGiven(cmd, {"--no-surface"})) v.noSurface = !s.render.drawSurface;
  if (!anyGiven(cmd, {"--overlay"})) v.overlay = s.overlay;
}

// The thin and the classical view of the same options: --eye/--target/--up
// and --crop belong to the view --context selects; the other one starts
// from its default framing at the same size.
Result<void> resolveBoth(const ViewOptions& v, const LoadedScene& scene, DesktopScene& out) {
  ViewOptions thin = v, context = v;
  thin.context = false;
  thin.crop.clear();
  thin.wireframe = false;  // the classical view's
  context.context = true;
  context.fit = false;
  context.overlay.clear();
  context.clampCrossing = false;
  context.backface = false;
  context.constantThickness = false;  // a thin-view option: not for the classical view
  if (v.context) {
    thin.eye.clear();
    thin.target.clear();
    thin.up.clear();
  } else {
    context.eye.clear();
    context.target.clear();
    context.up.clear();
  }
  auto t = resolveView(thin, scene);
  if (!t.ok()) return t.error();
  context.size = std::to_string(t->camera.width) + "x" + std::to_string(t->camera.height);
  auto c = resolveView(context, scene);
  if (!c.ok()) return c.error();
  out.thin = std::move(*t);
  out.context = std::move(*c);
  return {};
}

Result<int> runDesktop(DesktopCliOptions& o, const CLI::App* cmd, const GlobalOptions& g) {
  // No display: say so before loading anything.
  TV_TRY(DesktopWindow::checkDisplay());
  if (!o.desktop.screenshot.empty()) TV_TRY(checkPngOutput(o.desktop.screenshot, "--screenshot"));
  if (!o.desktop.screenshotWindow.empty())
    TV_TRY(checkPngOutput(o.desktop.screenshotWindow, "--screenshot-window"));
  o.inputs.quiet = g.quiet;
  o.inputs.streaming = o.desktop.streaming.mode;
  DesktopScene ds;
  ViewOptions view = o.view;
  const std::string& dir = o.desktop.sessionDir;
  const bool resume =
      !dir.empty() && std::filesystem::exists(std::filesystem::path(dir) / "session.json");
  std::optional<Shell> shell;
  if (resume) {
    if (anyGiven(cmd, kInputOptions))
      return badInput("--session", dir + " holds a session; drop the data options");
    if (anyGiven(cmd, {"--front", "--back", "--offset"}))
      return badInput(anyGiven(cmd, {"--front"})  ? "--front"
                      : anyGiven(cmd, {"--back"}) ? "--back"
                                                  : "--offset",
                      "the session holds per-vertex lengths; use the panel's front/back/offset");
    auto opened = openSession(dir, o.inputs);
    if (!opened.ok()) return opened.error();
    ds.settings = opened->data.settings;
    ds.scene = std::move(opened->scene);
    shell = std::move(opened->shell);
    viewFromSession(view, cmd, ds.settings);
  } else {
    if (!anyGiven(cmd, kInputOptions) && o.inputs.demo.empty()) o.inputs.demo = "scroll";
    auto inputs = sessionInputsFrom(o.inputs);
    if (!inputs.ok()) return inputs.error();
    auto loaded = loadScene(o.inputs);
    if (!loaded.ok()) return loaded.error();
    ds.scene = std::move(*loaded);
    ds.settings.inputs = *inputs;
  }
  for (const auto& w : ds.scene.warnings)
    if (!g.quiet) std::fprintf(stderr, "warning: %s\n", w.c_str());
  TV_TRY(resolveBoth(view, ds.scene, ds));
  // Each view's own options (--constant-thickness: thin, --wireframe:
  // classical) live in both views' params, so that a session keeps both.
  ds.thin.params.wireframe = ds.context.params.wireframe;
  ds.context.params.constantThickness = ds.thin.params.constantThickness;
  if (resume) {
    keepSessionRenderOptions(ds.thin.params, ds.settings.render, cmd);
    keepSessionRenderOptions(ds.context.params, ds.settings.render, cmd);
  }
  ds.settings.overlay = ds.thin.overlay;
  if (resume && ds.settings.camera && !anyGiven(cmd, kCameraOptions)) {
    // The session's camera, at this window's size.
    Camera c = *ds.settings.camera;
    c.width = ds.thin.camera.width;
    c.height = ds.thin.camera.height;
    c.orthoWidth = c.orthoHeight * double(c.width) / double(c.height);
    ds.thin.camera = c;
  }
  if (!shell) shell = Shell::build(std::move(ds.scene.mesh), ds.thin.front, ds.thin.back);
  applyShellOptions(*shell, ds.thin, g.quiet);
  ds.shell = std::move(*shell);
  // resolveView needs M_flat: keep it in the scene as openSession does.
  ds.scene.mesh = MeshPair{};
  ds.scene.mesh.flat = ds.shell.mesh.flat;
  if (!resume) {
    ds.settings.render = ds.thin.params;
    ds.settings.front = ds.thin.front;
    ds.settings.back = ds.thin.back;
    ds.settings.context = view.context;
  }
  auto app = DesktopApp::create(std::move(ds), o.desktop, g);
  if (!app.ok()) return app.error();
  return (*app)->run();
}

}  // namespace

CommandRun addDesktopCommand(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<DesktopCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "desktop",
      "Open the desktop window: the thin view (or the classical view) with the control panel");
  addSceneInputOptions(*cmd, o->inputs);
  cmd->add_option("--session", o->desktop.sessionDir,
                  "Session folder: continued if it holds one, else created from the data "
                  "options; saved on exit, on S and every 10 s while editing")
      ->group("Data");
  addViewOptions(*cmd, o->view);
  addStreamingOptions(*cmd, o->desktop.streaming, false);
  auto& d = o->desktop;
  cmd->add_option("--panel-width", d.panelWidth,
                  "Width of the panel docked right of the view, pixels (--size is the view's)")
      ->check(CLI::Range(120, 2000))
      ->capture_default_str()
      ->group("Window");
  cmd->add_flag("--no-panel", d.noPanel, "No panel: the window is the 3-D view alone")
      ->group("Window");
  cmd->add_option("--brush-radius", d.brushRadius,
                  "Start radius of the screen-circle brush, pixels")
      ->check(CLI::Range(1.0, 200.0))
      ->capture_default_str()
      ->group("Window");
  cmd->add_option("--frames", d.frames, "Exit after this many frames (tests, scripts)")
      ->check(CLI::PositiveNumber)
      ->group("Window");
  cmd->add_option("--screenshot", d.screenshot,
                  "On exit, save the last frame's 3-D view area as PNG (without the panel and "
                  "the brush and selection outlines)")
      ->group("Window");
  cmd->add_option("--screenshot-window", d.screenshotWindow,
                  "On exit, save the whole window (view, panel and outlines) as PNG")
      ->group("Window");
  cmd->add_option("--dump-state", d.dumpState,
                  "On exit, write the window's state as JSON (tool, brush, selection, undo, "
                  "frame and render counts, validation messages)")
      ->group("Window");
  cmd->add_option("--ready-file", d.readyFile,
                  "Write this file once the first frame is on screen (scripted input waits on it)")
      ->group("Window");
  cmd->add_option("--device", d.device, "Vulkan device index (default: the best that presents)")
      ->check(CLI::NonNegativeNumber)
      ->group("Window");
  return [o, cmd, &g]() -> Result<int> { return runDesktop(*o, cmd, g); };
}

Result<int> runMainJob(const GlobalOptions& g) {
  // 1. XR when an OpenXR runtime with an HMD answers.
  if (xrRuntimeAnswers(g.verbose)) {
    if (!g.quiet)
      std::fprintf(stderr,
                   "thinvol: an OpenXR runtime answers; starting the XR session on the "
                   "built-in scroll demo\n");
    return runXrDemo(g);
  }
  // 2. The desktop window when a display exists.
  if (DesktopWindow::checkDisplay().ok()) {
    if (!g.quiet)
      std::fprintf(stderr,
                   "thinvol: no XR runtime; opening the desktop window on the built-in scroll "
                   "demo\n");
    DesktopCliOptions o;
    o.inputs.demo = "scroll";
    Result<int> r = runDesktop(o, nullptr, g);
    // A display without a Vulkan device that can present to it: the
    // headless render still works (on the CPU reference if need be).
    if (r.ok() || r.error().code != ErrorCode::Unsupported) return r;
    if (!g.quiet)
      std::fprintf(stderr, "warning: desktop: %s; falling back to the headless render\n",
                   r.error().message().c_str());
  }
  // 3. Neither: the headless render of the demo.
  return renderDemoHeadless(g);
}

}  // namespace thinvol::app
