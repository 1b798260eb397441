// Settings from config/*.toml (toml++): render defaults and transfer-function
// presets, layered: the shipped file, the user's ~/.config/thinvol file, then
// --config FILE. Command-line options override all of them.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "scene/RenderParams.hpp"
#include "scene/Result.hpp"

namespace thinvol::app {

struct TfPreset {
  double tfMin = 0.0, tfMax = 255.0;
};

struct RenderConfig {
  double stepVoxels = 0.5;
  double earlyTerminationAlpha = 0.995;
  int isoRefinement = 10;
  double opacityScale = 1.0;
  std::map<std::string, TfPreset> tfPresets;
};

// Loads and layers the files; a file that does not parse or holds a wrong
// value is one Error naming it.
Result<RenderConfig> loadRenderConfig(const std::optional<std::string>& userFile);

}  // namespace thinvol::app
