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
  // Defaults of the march options; the command-line flags turn them on
  // (--preintegrated, --constant-thickness) or off (--no-ess).
  bool preintegrated = false;      // dvr with the pre-integrated table
  bool constantThickness = false;  // thin view: front/back scaled by 1/|r̄·n̄|
  bool emptySpaceSkipping = true;
  std::map<std::string, TfPreset> tfPresets;
};

// Loads and layers the files; a file that does not parse or holds a wrong
// value is one Error naming it.
Result<RenderConfig> loadRenderConfig(const std::optional<std::string>& userFile);

// The config's march options into params (after the command-line options
// set them): preintegrated only in dvr, constantThickness only in the thin
// view (context false); an option given on the command line stays.
void applyMarchDefaults(const RenderConfig& config, RenderParams& params, bool context);

}  // namespace thinvol::app
