#include "Config.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <toml++/toml.h>

namespace thinvol::app {

namespace {

namespace fs = std::filesystem;

Result<void> overlay(const fs::path& file, RenderConfig& c) {
  toml::table t;
  try {
    t = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    return badInput(file.string(), std::string(e.description()) + " (line " +
                                       std::to_string(e.source().begin.line) + ")");
  }
  auto number = [&](toml::node_view<toml::node> n, const char* key, double& out, double lo,
                    double hi) -> Result<void> {
    if (!n) return {};
    auto v = n.value<double>();
    if (!v || !(*v >= lo && *v <= hi))
      return badInput(file.string(), std::string(key) + " must be a number in [" +
                                         std::to_string(lo) + ", " + std::to_string(hi) + "]");
    out = *v;
    return {};
  };
  TV_TRY(number(t["render"]["step_voxels"], "render.step_voxels", c.stepVoxels, 1e-3, 64.0));
  TV_TRY(number(t["render"]["early_termination_alpha"], "render.early_termination_alpha",
                c.earlyTerminationAlpha, 0.5, 2.0));
  TV_TRY(number(t["render"]["opacity_scale"], "render.opacity_scale", c.opacityScale, 0.0, 1e3));
  double refinement = c.isoRefinement;
  TV_TRY(number(t["render"]["iso_refinement"], "render.iso_refinement", refinement, 0.0, 40.0));
  c.isoRefinement = int(refinement);
  auto flag = [&](toml::node_view<toml::node> n, const char* key, bool& out) -> Result<void> {
    if (!n) return {};
    auto v = n.value_exact<bool>();
    if (!v) return badInput(file.string(), std::string(key) + " must be true or false");
    out = *v;
    return {};
  };
  TV_TRY(flag(t["render"]["preintegrated"], "render.preintegrated", c.preintegrated));
  TV_TRY(flag(t["render"]["constant_thickness"], "render.constant_thickness", c.constantThickness));
  TV_TRY(flag(t["render"]["empty_space_skipping"], "render.empty_space_skipping",
              c.emptySpaceSkipping));
  if (auto* presets = t["tf_presets"].as_table()) {
    for (auto&& [name, node] : *presets) {
      auto* p = node.as_table();
      std::string key = "tf_presets." + std::string(name.str());
      if (!p) return badInput(file.string(), key + " must be a table with tf_min and tf_max");
      TfPreset preset;
      auto lo = (*p)["tf_min"].value<double>(), hi = (*p)["tf_max"].value<double>();
      if (!lo || !hi || !std::isfinite(*lo) || !std::isfinite(*hi) || !(*hi > *lo))
        return badInput(file.string(), key + " needs finite numbers tf_min < tf_max");
      preset.tfMin = *lo;
      preset.tfMax = *hi;
      c.tfPresets[std::string(name.str())] = preset;
    }
  }
  return {};
}

}  // namespace

Result<RenderConfig> loadRenderConfig(const std::optional<std::string>& userFile) {
  RenderConfig c;
  fs::path shipped = fs::path(THINVOL_CONFIG_DIR) / "render.toml";
  std::error_code ec;
  if (fs::exists(shipped, ec)) TV_TRY(overlay(shipped, c));
  if (const char* home = std::getenv("HOME")) {
    fs::path user = fs::path(home) / ".config" / "thinvol" / "render.toml";
    if (fs::exists(user, ec)) TV_TRY(overlay(user, c));
  }
  if (userFile) {
    if (!fs::is_regular_file(*userFile, ec)) return badInput(*userFile, "no such config file");
    TV_TRY(overlay(*userFile, c));
  }
  return c;
}

void applyMarchDefaults(const RenderConfig& config, RenderParams& params, bool context) {
  params.preintegrated =
      params.preintegrated || (config.preintegrated && params.mode == RenderMode::Dvr);
  params.constantThickness = params.constantThickness || (config.constantThickness && !context);
  params.emptySpaceSkipping = params.emptySpaceSkipping && config.emptySpaceSkipping;
}

}  // namespace thinvol::app
