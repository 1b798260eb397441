// View and render options of spec §3, shared by render (and later desktop,
// xr, bench): mode, transfer function, front/back, step, camera, size.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "Config.hpp"
#include "SceneInputs.hpp"
#include "scene/Camera.hpp"
#include "scene/RenderParams.hpp"
#include "scene/ValueStats.hpp"

namespace thinvol::app {

struct ViewOptions {
  std::string mode;
  std::optional<double> tfMin, tfMax, iso, front, back, step;
  std::optional<double> offset;  // --offset MM: every vertex's slab offset
  std::string tfPreset;
  std::optional<std::string> configFile;
  std::string camera = "persp";
  bool fit = false;
  std::string size;
  std::vector<double> eye, target, up;
  double fov = 40.0;
  std::optional<double> orthoHeight;
  bool context = false;
  std::vector<double> crop;
  bool noSurface = false;
  bool backface = false;
  std::string overlay;  // "", "distortion" or "crossing" (thin view)
  bool clampCrossing = false;
  // Views and overlays of the classical view (views branch).
  bool wireframe = false;  // --wireframe: M_curv's edges in the classical view
  // Marching options (ess branch).
  bool preintegrated = false;      // dvr with the pre-integrated table
  bool constantThickness = false;  // thin view: front/back scaled by 1/|r̄·n̄|
  bool noEss = false;              // empty-space skipping off
  bool annotate = false;           // render: orientation labels and a scale bar (thin view)
};

void addViewOptions(CLI::App& cmd, ViewOptions& o);

// The transfer function's defaults derived from the data. uint8 volumes:
// [min + (max - min) / 4, max], iso at mid-range (the phantoms' habit).
// 16-bit and float volumes: the 1st to 99.5th percentile of the values the
// thin view samples around M_curv (scene/ValueStats.hpp), iso in the middle
// of that window; the value range rule when nothing could be sampled.
struct DataWindow {
  double tfMin = 0.0, tfMax = 1.0, iso = 0.5;
  bool fromSamples = false;  // the percentile rule
  SampleStats stats;         // what was sampled (empty for uint8)
};
DataWindow dataWindow(const LoadedScene& scene, double front, double back);

struct ResolvedView {
  RenderParams params;
  Camera camera;
  double front = 1.0, back = 1.0;
  std::optional<double> offset;  // given: every vertex's offset (applyShellOptions)
  bool annotate = false;
  bool context = false;
  std::string overlay;
  bool clampCrossing = false;
};

// Fills in defaults and checks the combination. Precedence: command-line
// options, then --tf-preset, then the demo's meta.json settings, then
// config/render.toml (and its overrides), then values derived from the data.
Result<ResolvedView> resolveView(const ViewOptions& o, const LoadedScene& scene);

// After the Shell is built: --offset (every vertex), --clamp-crossing (front/back limited to 0.9 of
// the focal distance where rays cross; says how many vertices changed unless
// quiet), then --overlay (the distortion or ray-crossing map on the flat view).
void applyShellOptions(Shell& shell, const ResolvedView& view, bool quiet);

}  // namespace thinvol::app
