// View and render options of spec §3, shared by render (and later desktop,
// xr, bench): mode, transfer function, front/back, step, camera, size.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "SceneInputs.hpp"
#include "scene/Camera.hpp"
#include "scene/RenderParams.hpp"

namespace thinvol::app {

struct ViewOptions {
  std::string mode;
  std::optional<double> tfMin, tfMax, iso, front, back;
  double step = 0.5;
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
};

void addViewOptions(CLI::App& cmd, ViewOptions& o);

struct ResolvedView {
  RenderParams params;
  Camera camera;
  double front = 1.0, back = 1.0;
  bool context = false;
};

// Fills in defaults (the demo's meta, else values derived from the data) and
// checks the combination.
Result<ResolvedView> resolveView(const ViewOptions& o, const LoadedScene& scene);

}  // namespace thinvol::app
