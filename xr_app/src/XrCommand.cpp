// thinvol xr: the immersive session (spec §5). Loads the scene (or a
// session), starts OpenXR with the renderer's Vulkan device made through the
// runtime, places the panel, runs the frame loop, and saves the session on
// every way out. Never reads standard input.
#include <algorithm>
#include <chrono>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>

#include "Commands.hpp"
#include "SceneInputs.hpp"
#include "SessionRenderOptions.hpp"
#include "SessionScene.hpp"
#include "StopSignals.hpp"
#include "Streaming.hpp"
#include "ViewOptions.hpp"
#include "XrBindings.hpp"
#include "XrCheck.hpp"
#include "XrFrameLoop.hpp"
#include "XrMirror.hpp"
#include "XrProgram.hpp"
#include "XrRoomLayers.hpp"
#include "XrTablet.hpp"
#include "XrTabletControl.hpp"
#include "interaction/SessionAutosave.hpp"

namespace thinvol::app {

namespace {

struct XrOptions {
  SceneInputOptions inputs;
  ViewOptions view;
  StreamingOptions streaming;
  std::string session, capture, eyeSize, mirrorScreenshot;
  bool mirror = false, noMiniature = false;
  std::optional<std::string> bindings;
  int frames = 0;
  double panelWidth = 0.0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

bool parseEyeSize(const std::string& s, int& w, int& h) {
  const auto x = s.find('x');
  if (x == std::string::npos) return false;
  try {
    std::size_t a = 0, b = 0;
    w = std::stoi(s.substr(0, x), &a);
    h = std::stoi(s.substr(x + 1), &b);
    return a == x && b == s.size() - x - 1 && w > 0 && h > 0 && w <= 8192 && h <= 8192;
  } catch (const std::exception&) {
    return false;
  }
}

bool anyDataOption(const CLI::App& cmd) {
  for (const char* n : {"--demo", "--volume", "--curved", "--flat", "--flat-from-uv"})
    if (cmd.count(n) > 0) return true;
  return false;
}

}  // namespace

CommandRun addXrCommand(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<XrOptions>();
  CLI::App* cmd = app.add_subcommand(
      "xr", "Immersive stereo session (OpenXR + Vulkan): paint the life-size panel");
  addSceneInputOptions(*cmd, o->inputs);
  cmd->add_option("--session", o->session,
                  "Session folder: continued if it holds a session, else started from the data "
                  "options; saved on every exit and autosaved while painting")
      ->group("Data");
  addViewOptions(*cmd, o->view);
  addStreamingOptions(*cmd, o->streaming, false);
  // The headset is the camera, and the classical view is the miniature
  // beside the panel (always with M_curv): those options of `render` do not
  // apply.
  for (const char* name : {"--camera", "--fit", "--size", "--eye", "--target", "--up", "--fov",
                           "--ortho-height", "--backface", "--context", "--crop", "--no-surface"})
    cmd->remove_option(cmd->get_option(name));
  cmd->add_option("--frames", o->frames,
                  "Exit after this many rendered frames (tests; 0: until the runtime ends)")
      ->check(CLI::NonNegativeNumber)
      ->group("XR");
  cmd->add_option("--capture", o->capture,
                  "Folder for left.png, right.png and views.json of the last frame")
      ->group("XR");
  cmd->add_option("--panel-width", o->panelWidth,
                  "Panel width in metres (default: life-size up to 2.5 m, else 2.5 m)")
      ->check(CLI::PositiveNumber)
      ->group("XR");
  cmd->add_option("--eye-size", o->eyeSize,
                  "Eye image size WxH (default: the runtime's recommended size)")
      ->group("XR");
  cmd->add_flag("--mirror", o->mirror,
                "Show the left eye in a desktop window (never holds up the headset's frames)")
      ->group("XR");
  cmd->add_option("--mirror-screenshot", o->mirrorScreenshot,
                  "PNG of the last frame the --mirror window showed")
      ->group("XR");
  cmd->add_flag("--no-miniature", o->noMiniature,
                "Start with the world-in-miniature beside the panel hidden (the tablet's "
                "\"context view\" shows it)")
      ->group("XR");
  cmd->add_option("--bindings", o->bindings,
                  "Controller bindings TOML file over config/bindings.toml (docs/xr.md)")
      ->group("XR");

  return [o, cmd, &g]() -> Result<int> {
    o->inputs.quiet = g.quiet;
    o->inputs.streaming = o->streaming.mode;
    int eyeW = 0, eyeH = 0;
    if (!o->eyeSize.empty() && !parseEyeSize(o->eyeSize, eyeW, eyeH))
      return badInput("--eye-size", "expected WxH (1..8192), got '" + o->eyeSize + "'");
    if (!o->mirrorScreenshot.empty() && !o->mirror)
      return badInput("--mirror-screenshot", "needs --mirror");
    if (!o->mirrorScreenshot.empty())
      TV_TRY(checkPngOutput(o->mirrorScreenshot, "--mirror-screenshot"));
    auto bindings = loadXrBindings(o->bindings);
    if (!bindings) return bindings.error();

    // The session or the data.
    namespace fs = std::filesystem;
    std::error_code ec;
    const bool continueSession =
        !o->session.empty() && fs::exists(fs::path(o->session) / "session.json", ec);
    interaction::SessionSettings settings;
    LoadedScene scene;
    std::optional<Shell> shell;
    if (continueSession) {
      if (anyDataOption(*cmd))
        return badInput("--session",
                        o->session + " holds a session: give either it or the data options");
      if (o->view.offset)
        return badInput("--offset", "the session holds per-vertex offsets; use the tablet's "
                                    "offset slider or layer buttons");
      auto opened = openSession(o->session, o->inputs);
      if (!opened) return opened.error();
      settings = opened->data.settings;
      scene = std::move(opened->scene);
      shell = std::move(opened->shell);
      if (o->view.mode.empty()) o->view.mode = std::string(toString(settings.render.mode));
      if (!o->view.tfMin && o->view.tfPreset.empty()) o->view.tfMin = settings.render.tfMin;
      if (!o->view.tfMax && o->view.tfPreset.empty()) o->view.tfMax = settings.render.tfMax;
      if (!o->view.iso) o->view.iso = settings.render.iso;
      if (!o->view.step) o->view.step = settings.render.stepVoxels;
    } else {
      if (!anyDataOption(*cmd))
        return badInput("xr", "give --demo NAME, --volume/--curved/--flat, or --session DIR");
      auto inputs = sessionInputsFrom(o->inputs);
      if (!inputs) return inputs.error();
      auto loaded = loadScene(o->inputs);
      if (!loaded) return loaded.error();
      scene = std::move(*loaded);
      settings.inputs = *inputs;
    }
    for (const auto& w : scene.warnings)
      if (!g.quiet) std::fprintf(stderr, "warning: %s\n", w.c_str());
    if (continueSession && o->view.overlay.empty()) o->view.overlay = settings.overlay;
    auto view = resolveView(o->view, scene);
    if (!view) return view.error();
    if (continueSession) keepSessionRenderOptions(view->params, settings.render, cmd);
    if (!shell) {
      shell = Shell::build(std::move(scene.mesh), view->front, view->back);
      settings.front = view->front;
      settings.back = view->back;
    }
    applyShellOptions(*shell, *view, g.quiet);
    settings.render = view->params;
    settings.context = view->context;
    settings.overlay = view->overlay;

    // OpenXR: no runtime is its own exit code (the main job falls back).
    auto program = XrProgram::create(g.verbose);
    if (!program) {
      std::fprintf(stderr, "error: %s\n", program.error().message().c_str());
      return kExitNoXrRuntime;
    }
    gpu::RendererOptions ro;
    TV_TRY((*program)->addRendererHooks(ro));
    std::unique_ptr<XrMirror> mirror;
    if (o->mirror) {
      // The window before the instance: its surface picks the device's queue.
      auto m = XrMirror::open(eyeW > 0 ? eyeW : 640, eyeH > 0 ? eyeH : 480, ro);
      if (!m) return m.error();
      mirror = std::move(*m);
    }
    auto renderer = gpu::Renderer::create(ro);
    if (!renderer) return renderer.error();
    if (mirror) mirror->start((*renderer)->device(), !o->mirrorScreenshot.empty());
    // A streamed volume: pumped every frame (never waited on); its region
    // follows the shell after edits, at most every two seconds.
    std::unique_ptr<gpu::VolumeStreamer> streamer;
    if (scene.source) {
      auto so = streamerOptions(o->streaming);
      if (!so) return so.error();
      *so = interactiveOptions(*so);
      auto s = gpu::VolumeStreamer::create(**renderer, *scene.source,
                                           interactiveRegion(*shell, view->params), *so);
      if (!s) return s.error();
      streamer = std::move(*s);
      if (!g.quiet) printStreamPlan(streamer->plan(), *scene.source, so->brickSize);
    } else {
      TV_TRY((*renderer)->setVolume(scene.volume));
    }
    std::atomic<bool> regionDirty{false};
    auto lastRegion = std::chrono::steady_clock::now();
    auto lastViews = lastRegion - std::chrono::hours(1);  // the first frame orders them
    constexpr std::size_t kXrViewTierFaces = 200000;
    TV_TRY((*renderer)->setShell(*shell));
    XrProgram& xrp = **program;
    xrp.createSession(**renderer);
    if (!g.quiet)
      std::fprintf(stderr, "xr: %s, %s, Vulkan device %s\n", xrp.runtimeName().c_str(),
                   xrp.systemName().c_str(), (*renderer)->deviceName().c_str());

    auto configViews = xrp.viewConfigurationViews();
    CHECK_MSG(configViews.size() == 2, "the stereo view configuration has no two views");
    const int recW = int(configViews[0].recommendedImageRectWidth);
    const int recH = int(configViews[0].recommendedImageRectHeight);
    if (eyeW == 0) {
      eyeW = recW;
      eyeH = recH;
    }
    eyeW = std::min(eyeW, int(configViews[0].maxImageRectWidth));
    eyeH = std::min(eyeH, int(configViews[0].maxImageRectHeight));

    glm::dvec3 lo, hi;
    shell->flatBounds(lo, hi);
    const glm::dmat4 T_local_flat = defaultPanelPose(lo, hi, o->panelWidth);
    interaction::BrushIndex index(shell->mesh.flat);
    std::mutex shellMutex;
    auto swapchains = std::make_unique<XrSwapchains>(xrp, 2, eyeW, eyeH);
    auto input = std::make_unique<XrInput>(xrp, *bindings, g.quiet);
    auto inter = std::make_unique<XrInteraction>(*shell, index, settings.tool, T_local_flat);

    auto save = [&, dir = o->session]() -> Result<void> {
      interaction::SessionSettings s;
      std::vector<glm::dvec3> curved;
      std::vector<double> front, back, offset;
      {
        std::lock_guard<std::mutex> lock(shellMutex);
        s = settings;
        s.tool = inter->tool();
        curved = shell->mesh.curved;
        front = shell->front;
        back = shell->back;
        offset = shell->offset;
      }
      return interaction::saveSession(dir, s, curved, shell->mesh.faces, front, back, offset);
    };
    std::unique_ptr<interaction::SessionAutosave> autosave;
    if (!o->session.empty()) autosave = std::make_unique<interaction::SessionAutosave>(save);

    XrFrameLoop loop(xrp, **renderer, *swapchains, *input, *inter, *shell, view->params, shellMutex,
                     [&] {
                       regionDirty = true;
                       if (autosave) autosave->markDirty();
                     });
    // The world-in-miniature beside the panel, in the eyes' frames (the
    // classical view of the volume on a pedestal, with M_curv and the
    // session's crop box); the floor grid and the laser as quad layers.
    {
      glm::dvec3 boxLo, boxHi;
      sceneVoxelBox(scene, boxLo, boxHi);
      loop.setMiniatureBox(boxLo, boxHi);
    }
    loop.setMiniatureCrop(view->params.crop);
    loop.setMiniatureVisible(!o->noMiniature);
    auto quadUpload = std::make_unique<XrEyeUpload>((*renderer)->device());
    auto room = std::make_unique<XrRoomLayers>(xrp);
    room->uploadFloor(*quadUpload);
    // The tablet: the panel at the left grip, the right aim as its mouse.
    auto tablet = std::make_unique<XrTablet>(xrp, (*renderer)->device());
    XrTabletTargets targets{**renderer,
                            *shell,
                            shellMutex,
                            *inter,
                            loop,
                            *room,
                            settings,
                            [&] {
                              if (autosave) autosave->markDirty();
                            },
                            nullptr,
                            lo,
                            hi,
                            g.verbose};
    // The selection's M_curv box crops the miniature (none: the session's).
    targets.setCrop = [&](std::optional<Box> crop) {
      loop.setMiniatureCrop(crop ? crop : view->params.crop);
    };
    if (autosave)
      targets.save = [&]() -> Result<void> {
        autosave->markDirty();
        return autosave->flush();
      };
    auto tabletControl = std::make_unique<XrTabletControl>(
        std::move(targets), sceneValueRange(scene), scene.volume.minSpacing());
    XrTime lastTabletTime = 0;
    Result<void> tabletError;
    loop.setInputFilter([&](XrInputState& in) { tablet->takePointer(in); });
    if (mirror)
      loop.setMirror(
          [&](VkImage image, VkFormat format, int w, int h) { mirror->show(image, format, w, h); });
    Result<void> streamError;
    loop.addExtraLayers([&](XrTime time, const XrInputState& in,
                            std::vector<XrCompositionLayerBaseHeader*>& layers) {
      if (streamer && streamError) {
        const auto now = std::chrono::steady_clock::now();
        if (regionDirty && now - lastRegion > std::chrono::seconds(2)) {
          regionDirty = false;
          lastRegion = now;
          std::lock_guard<std::mutex> lock(shellMutex);
          if (auto r = streamer->setRegion(interactiveRegion(*shell, view->params)); !r)
            tabletControl->setStreaming(r.error().message());
        }
        // What the eyes see is read first: renewed every 2 s while bricks
        // are missing, for shells small enough that it costs no frame
        // (setViews is linear in the faces).
        if (shell->mesh.faces.size() <= kXrViewTierFaces && !loop.eyeCameras().empty() &&
            now - lastViews > std::chrono::seconds(2) && !streamer->progress().complete()) {
          lastViews = now;
          std::lock_guard<std::mutex> lock(shellMutex);
          streamer->setViews(loop.eyeCameras(), false);
        }
        if (auto r = streamer->pump(interactiveBudgetScale(loop.lastFrameMs())); !r)
          streamError = r.error();
        tabletControl->setStreaming(streamStatus(streamer->progress()));
      }
      room->append(layers);
      tabletControl->updateLabels();
      if (auto labels = tabletControl->takePanelLabels()) {
        room->setPanelLabels(*quadUpload, *labels);
        loop.setPanelLabels(tabletControl->panelLabels(), *labels);
      }
      room->appendPanelLabels(inter->T_local_flat(), lo, hi, layers);
      if (in.layerStep != 0 && tabletError) tabletError = tabletControl->stepLayer(in.layerStep);
      room->appendLaser(*quadUpload, in.rightAim, inter->T_local_flat(), loop.headPosition(),
                        layers);
      if (in.leftGrip.valid) {
        const double dt = lastTabletTime ? double(time - lastTabletTime) * 1e-9 : 0.016;
        lastTabletTime = time;
        if (tabletError) tabletError = tabletControl->frame(*tablet, loop.lastFrameMs(), dt);
        layers.push_back(tablet->layer(in.leftGrip));
      }
    });

    XrLoopOptions lo2;
    lo2.frames = o->frames;
    lo2.capture = o->capture;
    lo2.verbose = g.verbose;
    lo2.quiet = g.quiet;
    lo2.stop = &stopRequested();
    StopSignals signals;

    // Every way out saves: a normal end, a lost session or instance, and an
    // internal error (rethrown after the save).
    Result<XrLoopStats> stats = XrLoopStats{};
    bool lost = false;
    auto finish = [&] {
      {
        std::lock_guard<std::mutex> lock(shellMutex);
        inter->finishStroke();
      }
      if (autosave) {
        autosave->markDirty();  // the exit save (spec §4), also without edits
        return autosave->flush();
      }
      return Result<void>{};
    };
    try {
      stats = loop.run(lo2);
      lost = xrp.lost();
    } catch (const XrLost& e) {
      lost = true;
      if (!g.quiet) std::fprintf(stderr, "xr: %s\n", e.what());
    } catch (...) {
      (void)finish();
      // The session goes before the renderer's Vulkan device it uses.
      mirror.reset();
      tabletControl.reset();
      tablet.reset();
      room.reset();
      quadUpload.reset();
      input.reset();
      swapchains.reset();
      xrp.destroySession();
      throw;
    }
    auto saved = finish();
    if (mirror && !o->mirrorScreenshot.empty() && mirror->lastImage().width > 0)
      TV_TRY(writePng(o->mirrorScreenshot, mirror->lastImage()));
    if (mirror && g.verbose)
      std::fprintf(stderr, "xr: mirror showed %d frames, skipped %d\n", mirror->shown(),
                   mirror->skipped());
    mirror.reset();
    tabletControl.reset();
    tablet.reset();
    room.reset();
    quadUpload.reset();
    const std::vector<std::string> profiles = input->suggestedProfiles();
    input.reset();
    swapchains.reset();
    xrp.destroySession();

    if (!saved) return saved.error();
    if (!tabletError) return tabletError.error();
    if (!streamError) return streamError.error();
    if (!stats) return stats.error();
    if (lost && !g.quiet)
      std::fprintf(stderr, "xr: the runtime ended the session (loss pending)%s\n",
                   o->session.empty() ? "" : "; session saved");
    if (streamer && !g.quiet) {
      const gpu::StreamProgress p = streamer->progress();
      std::fprintf(stderr, "xr: streamed %s of chunks, %llu of %llu bricks resident\n",
                   byteText(p.bytesRead).c_str(), (unsigned long long)p.resident,
                   (unsigned long long)p.wanted);
    }
    if (!g.quiet) {
      std::fprintf(stderr,
                   "xr: %d frames (%d rendered), eye %dx%d (recommended %dx%d), median frame "
                   "%.1f ms, median eyes render %.1f ms (GPU %.1f ms, %d frames reused), %zu "
                   "strokes\n",
                   stats->total, stats->rendered, eyeW, eyeH, recW, recH, median(stats->frameMs),
                   median(stats->renderMs), median(stats->gpuMs), stats->reused, inter->strokes());
      std::string list;
      for (const auto& p : profiles) list += (list.empty() ? "" : ", ") + p;
      if (g.verbose) std::fprintf(stderr, "xr: bindings suggested for %s\n", list.c_str());
    }
    if ((*renderer)->instance().validationEnabled())
      std::fprintf(stderr, "validation: vulkan %u warnings, %u errors; openxr %u messages\n",
                   (*renderer)->instance().warningCount(), (*renderer)->instance().errorCount(),
                   xrp.validationMessages());
    return 0;
  };
}

}  // namespace thinvol::app

namespace thinvol::app {

bool xrRuntimeAnswers(bool verbose) {
  // A runtime and an HMD answer: the same instance and system the session
  // would make, destroyed again before the session's own.
  return XrProgram::create(verbose).ok();
}

Result<int> runXrDemo(const GlobalOptions& g) {
  CLI::App app;
  CommandRun run = addXrCommand(app, g);
  app.parse("xr --demo scroll", false);
  return run();
}

}  // namespace thinvol::app
