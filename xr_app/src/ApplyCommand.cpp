// thinvol apply: replays a strokes file (spec §4) on a scene or a session and
// writes the resulting session folder — the scriptable path to every edit
// the XR app can make.
#include <cstdio>
#include <memory>

#include "Commands.hpp"
#include "SceneInputs.hpp"
#include "SessionRenderOptions.hpp"
#include "SessionScene.hpp"
#include "ViewOptions.hpp"
#include "interaction/Brush.hpp"
#include "interaction/Session.hpp"
#include "interaction/Strokes.hpp"

namespace thinvol::app {

namespace {

struct ApplyOptions {
  SceneInputOptions inputs;
  ViewOptions view;
  std::string session, strokes, out;
};

bool anyGiven(const CLI::App& cmd, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (cmd.count(n) > 0) return true;
  return false;
}

const std::initializer_list<const char*> kInputOptions = {
    "--demo",         "--volume",           "--curved",    "--flat",
    "--flat-from-uv", "--mesh-units",       "--mesh-space", "--dims", "--type",
    "--spacing",      "--raw-header-bytes", "--big-endian"};
const std::initializer_list<const char*> kCameraOptions = {
    "--camera", "--fit", "--size",         "--eye",     "--target",
    "--up",     "--fov", "--ortho-height", "--backface"};

// With --session, the session's view is the base and options given on the
// command line override it field by field.
void viewFromSession(ViewOptions& v, const CLI::App& cmd, const interaction::SessionSettings& s) {
  if (v.mode.empty()) v.mode = std::string(toString(s.render.mode));
  // A preset or settings file given now outranks what the session kept.
  if (v.tfPreset.empty()) {
    if (!v.tfMin) v.tfMin = s.render.tfMin;
    if (!v.tfMax) v.tfMax = s.render.tfMax;
  }
  if (!v.iso) v.iso = s.render.iso;
  if (!v.step && cmd.count("--config") == 0) v.step = s.render.stepVoxels;
  v.front = s.front;
  v.back = s.back;
  if (cmd.count("--context") == 0) v.context = s.context;
  if (v.crop.empty() && s.render.crop && v.context)
    v.crop = {s.render.crop->lo.x, s.render.crop->lo.y, s.render.crop->lo.z,
              s.render.crop->hi.x, s.render.crop->hi.y, s.render.crop->hi.z};
  if (cmd.count("--no-surface") == 0) v.noSurface = !s.render.drawSurface;
  if (cmd.count("--overlay") == 0 && !v.context) v.overlay = s.overlay;
}

}  // namespace

CommandRun addApplyCommand(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<ApplyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "apply", "Apply a strokes file to a scene or a session; write the session");
  addSceneInputOptions(*cmd, o->inputs);
  cmd->add_option("--session", o->session,
                  "Session folder to continue from (instead of --demo ...)")
      ->group("Data");
  addViewOptions(*cmd, o->view);
  cmd->add_option("--strokes", o->strokes, "Strokes file: a JSON list (docs/cli.md)")->required();
  cmd->add_option("--out", o->out,
                  "Session folder to write (created if missing; may be the --session folder)")
      ->required();
  return [o, cmd, &g]() -> Result<int> {
    o->inputs.quiet = g.quiet;
    // The strokes first: a typo should not wait for the volume to load.
    auto strokes = interaction::readStrokesFile(o->strokes);
    if (!strokes.ok()) return strokes.error();

    interaction::SessionSettings settings;
    LoadedScene scene;
    std::optional<Shell> shell;
    ViewOptions view = o->view;
    if (!o->session.empty()) {
      if (anyGiven(*cmd, kInputOptions))
        return badInput("--session", "give either --session or the data options, not both");
      if (anyGiven(*cmd, {"--front", "--back", "--offset"}))
        return badInput(cmd->count("--front")  ? "--front"
                        : cmd->count("--back") ? "--back"
                                               : "--offset",
                        "the session holds per-vertex lengths; --front/--back/--offset only set "
                        "the start values of a new session");
      auto opened = openSession(o->session, o->inputs);
      if (!opened.ok()) return opened.error();
      settings = opened->data.settings;
      scene = std::move(opened->scene);
      shell = std::move(opened->shell);
      viewFromSession(view, *cmd, settings);
    } else {
      auto inputs = sessionInputsFrom(o->inputs);
      if (!inputs.ok()) return inputs.error();
      auto loaded = loadScene(o->inputs);
      if (!loaded.ok()) return loaded.error();
      scene = std::move(*loaded);
      settings.inputs = *inputs;
    }
    for (const auto& w : scene.warnings)
      if (!g.quiet) std::fprintf(stderr, "warning: %s\n", w.c_str());
    if (view.annotate)
      return badInput("--annotate", "labels a rendered picture: use it with render or desktop");
    auto resolved = resolveView(view, scene);
    if (!resolved.ok()) return resolved.error();
    const bool fromSession = shell.has_value();
    if (!fromSession) shell = Shell::build(std::move(scene.mesh), resolved->front, resolved->back);
    // --clamp-crossing edits the lengths before the strokes (an overlay
    // changes nothing here; the session only records it).
    applyShellOptions(*shell, *resolved, g.quiet);

    // The render settings the session keeps: those of the view, except that
    // the config-file values stay the session's unless --config is given.
    RenderParams params = resolved->params;
    if (fromSession && cmd->count("--config") == 0) {
      params.opacityScale = settings.render.opacityScale;
      params.earlyTerminationAlpha = settings.render.earlyTerminationAlpha;
      params.isoRefinement = settings.render.isoRefinement;
      // The march options too (config defaults), unless their flags are given.
      keepSessionRenderOptions(params, settings.render, cmd);
    }
    settings.render = params;
    if (!resolved->context) settings.overlay = resolved->overlay;  // kept for the thin view
    settings.context = resolved->context;
    if (!fromSession) {
      settings.front = resolved->front;
      settings.back = resolved->back;
    }
    if (anyGiven(*cmd, kCameraOptions)) settings.camera = resolved->camera;

    interaction::BrushIndex index(shell->mesh.flat);
    interaction::ReplayResult replay = interaction::replayStrokes(*shell, index, *strokes);
    // The tool last used is the one the session continues with.
    if (!strokes->empty()) settings.tool = strokes->back().settings;
    TV_TRY(interaction::saveSession(o->out, settings, *shell));
    if (!g.quiet)
      std::printf("applied %zu strokes, %zu vertices touched (of %zu); session written to %s\n",
                  replay.strokes, replay.verticesTouched, shell->vertexCount(), o->out.c_str());
    return 0;
  };
}

}  // namespace thinvol::app
