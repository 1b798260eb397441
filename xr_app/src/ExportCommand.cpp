// thinvol export: hand the result to scroll tools (issue 7) — the surface
// volume (N 16-bit TIFF layers along the transformed orthogonal rays over the
// `--fit` view, with the rendered flat image), or M_curv as an OBJ with M_flat
// as its UVs.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "Commands.hpp"
#include "Progress.hpp"
#include "SceneInputs.hpp"
#include "SessionScene.hpp"
#include "StopSignals.hpp"
#include "ViewOptions.hpp"
#include "scene/LayerExport.hpp"
#include "scene/Mesh.hpp"

namespace thinvol::app {

namespace {

struct ExportOptions {
  SceneInputOptions inputs;
  ViewOptions view;  // only the rendering options below are registered
  int layers = 0;
  std::string out, format = "tiff";
  std::string session;
  int threads = 0;
};

// Volume Cartographer-style tools read per-vertex UVs in [0, 1]: M_flat's
// box is mapped onto them by its larger side (aspect kept, origin at 0).
std::vector<glm::dvec2> normalisedUV(const std::vector<glm::dvec3>& flat) {
  glm::dvec3 lo, hi;
  boundingBox(flat, lo, hi);
  double side = std::max(hi.x - lo.x, hi.y - lo.y);
  if (!(side > 0.0)) side = 1.0;
  std::vector<glm::dvec2> uv;
  uv.reserve(flat.size());
  for (const glm::dvec3& p : flat) uv.emplace_back((p.x - lo.x) / side, (p.y - lo.y) / side);
  return uv;
}

}  // namespace

CommandRun addExportCommand(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Write a surface volume (16-bit TIFF layers) or an OBJ with UVs for scroll tools");
  addSceneInputOptions(*cmd, o->inputs);
  cmd->add_option("--session", o->session,
                  "Session folder: its inputs, M_curv and per-vertex front/back (from apply)");
  cmd->add_option("--out", o->out, "Output folder (created)")->required();
  cmd->add_option(
         "--format", o->format,
         "tiff: layers/NN.tif + mask.png + render.png; obj: mesh.obj (M_curv, M_flat as UVs)")
      ->check(CLI::IsMember({"tiff", "obj"}))
      ->capture_default_str();
  cmd->add_option("--layers", o->layers, "tiff: number of layers from -front to +back (>= 1)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--size", o->view.size,
                  "tiff: layer width W (height from M_flat's aspect) or WxH (default: the demo's, "
                  "else 512)");
  cmd->add_option("--front", o->view.front, "Distance sampled before M_curv, mm")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--back", o->view.back, "Distance sampled past M_curv, mm")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--offset", o->view.offset,
                  "Signed slab offset, mm (positive away from the viewer): the layers span "
                  "[offset - front, offset + back]")
      ->check(CLI::Range(-1e6, 1e6));
  cmd->add_option("--mode", o->view.mode, "render.png: dvr, iso, iso-distance or mip")
      ->check(CLI::IsMember({"dvr", "iso", "iso-distance", "mip"}));
  cmd->add_option("--tf-min", o->view.tfMin, "render.png: transfer-function window start");
  cmd->add_option("--tf-max", o->view.tfMax, "render.png: transfer-function window end");
  cmd->add_option("--iso", o->view.iso, "render.png: iso value");
  cmd->add_option("--tf-preset", o->view.tfPreset, "render.png: window from config/render.toml");
  cmd->add_option("--config", o->view.configFile, "Settings file layered over config/render.toml");
  cmd->add_option("--threads", o->threads, "CPU threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  return [o, &g]() -> Result<int> {
    namespace fs = std::filesystem;
    const bool obj = o->format == "obj";
    if (!obj && o->layers < 1)
      return badInput("--layers", "missing: give the number of layers (tiff export)");
    o->inputs.quiet = g.quiet;
    o->inputs.needVolume = !obj;
    // The scene, and with --session the shell holding the session's edits.
    LoadedScene loaded;
    std::optional<Shell> sessionShell;
    if (!o->session.empty()) {
      if (!o->inputs.demo.empty() || !o->inputs.volume.empty() || !o->inputs.curved.empty())
        return badInput("--session", "give either --session or the data options, not both");
      if (o->view.front || o->view.back || o->view.offset)
        return badInput("--session", "holds per-vertex front/back/offset; drop --front/--back/--offset");
      auto opened = openSession(o->session, o->inputs);
      if (!opened.ok()) return opened.error();
      loaded = std::move(opened->scene);
      sessionShell = std::move(opened->shell);
      loaded.mesh = sessionShell->mesh;
    } else {
      auto s = loadScene(o->inputs);
      if (!s.ok()) return s.error();
      loaded = std::move(*s);
    }
    LoadedScene* scene = &loaded;
    const bool fromSession = sessionShell.has_value();
    for (const auto& w : scene->warnings)
      if (!g.quiet) std::fprintf(stderr, "warning: %s\n", w.c_str());
    // Everything is written into a sibling folder and moved into --out when
    // complete: an error or Ctrl+C leaves --out as it was.
    StopSignals signals;
    std::error_code ec;
    const fs::path out = normalOut(o->out);
    if (fs::exists(out, ec) && !fs::is_directory(out, ec))
      return badInput(out.string(), "exists and is not a folder");
    const fs::path staging = sibling(out, ".tmp-");
    fs::remove_all(staging, ec);
    fs::create_directories(staging, ec);
    if (ec) return ioError(out.string(), "cannot create the folder: " + ec.message());
    auto publish = [&](Result<void> written) -> Result<void> {
      if (written.ok()) written = publishExport(staging, out);
      fs::remove_all(staging, ec);
      return written;
    };

    if (obj) {
      std::vector<glm::dvec2> uv = normalisedUV(scene->mesh.flat);
      TV_TRY(publish(writeMesh(staging / "mesh.obj", scene->mesh.curved, scene->mesh.faces, &uv)));
      if (!g.quiet)
        std::fprintf(stderr, "wrote %s (M_curv, M_flat as UVs in [0, 1])\n",
                     (out / "mesh.obj").string().c_str());
      return 0;
    }

    o->view.fit = true;
    auto view = resolveView(o->view, *scene);
    if (!view.ok()) return publish(view.error()).error();
    Shell shell = sessionShell ? std::move(*sessionShell)
                               : Shell::build(std::move(scene->mesh), view->front, view->back);
    applyShellOptions(shell, *view, g.quiet);  // --offset
    LayerExportOptions lo;
    lo.layers = o->layers;
    lo.width = view->camera.width;
    lo.height = view->camera.height;
    lo.threads = o->threads;
    lo.cancel = &stopRequested();
    Result<LayerExportFiles> files = Error{};
    {
      Progress progress("export", g.quiet);
      lo.progress = [&](double f) { progress.update(f); };
      files = exportSurfaceVolume(scene->volume, shell, view->params, lo, staging);
      progress.finish();
    }
    if (stopRequested()) {
      fs::remove_all(staging, ec);
      std::fprintf(stderr, "error: %s: interrupted; nothing was written\n", out.string().c_str());
      return 130;
    }
    if (!files.ok()) return publish(files.error()).error();
    TV_TRY(publish({}));
    files->layerFolder = out / files->layerFolder.filename();
    files->mask = out / files->mask.filename();
    files->render = out / files->render.filename();
    if (!g.quiet) {
      char lengths[96];
      if (fromSession)
        std::snprintf(lengths, sizeof lengths, "the session's per-vertex front/back");
      else
        std::snprintf(lengths, sizeof lengths, "front %g mm .. back %g mm", view->front,
                      view->back);
      std::fprintf(stderr, "wrote %d layers of %d x %d (16-bit) to %s, %s, with %s and %s\n",
                   files->layers, files->width, files->height, files->layerFolder.string().c_str(),
                   lengths, files->mask.filename().string().c_str(),
                   files->render.filename().string().c_str());
    }
    return 0;
  };
}

}  // namespace thinvol::app
