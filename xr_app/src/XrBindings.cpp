#include "XrBindings.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include <toml++/toml.h>

namespace thinvol::app {

namespace fs = std::filesystem;

XrBindingTable defaultXrBindings() {
  const std::string r = "/user/hand/right/input/", l = "/user/hand/left/input/";
  auto poses = [&](std::map<std::string, std::vector<std::string>> m) {
    m["aim_pose"] = {r + "aim/pose", l + "aim/pose"};
    m["grip_pose"] = {r + "grip/pose", l + "grip/pose"};
    return m;
  };
  XrBindingTable t;
  // Spec §5: trigger value = pressure, squeeze = grab, thumbstick x/y =
  // strength/size, A/B = next/previous tool. Controllers without A/B use
  // the menu button (next) and, where there is one, the trackpad click.
  // The left hand steps the layer (the slab offset, one voxel): its upper
  // face button (B / Y) deeper, the lower one (A / X) shallower, and its
  // thumbstick flicked forward / back.
  t["/interaction_profiles/khr/simple_controller"] =
      poses({{"trigger", {r + "select/click"}}, {"next_tool", {r + "menu/click"}}});
  t["/interaction_profiles/valve/index_controller"] = poses({{"trigger", {r + "trigger/value"}},
                                                             {"squeeze", {r + "squeeze/value"}},
                                                             {"thumbstick", {r + "thumbstick"}},
                                                             {"next_tool", {r + "a/click"}},
                                                             {"previous_tool", {r + "b/click"}},
                                                             {"layer_deeper", {l + "b/click"}},
                                                             {"layer_shallower", {l + "a/click"}},
                                                             {"layer_stick", {l + "thumbstick"}}});
  t["/interaction_profiles/oculus/touch_controller"] = poses({{"trigger", {r + "trigger/value"}},
                                                              {"squeeze", {r + "squeeze/value"}},
                                                              {"thumbstick", {r + "thumbstick"}},
                                                              {"next_tool", {r + "a/click"}},
                                                              {"previous_tool", {r + "b/click"}},
                                                              {"layer_deeper", {l + "y/click"}},
                                                              {"layer_shallower", {l + "x/click"}},
                                                              {"layer_stick", {l + "thumbstick"}}});
  t["/interaction_profiles/htc/vive_controller"] = poses({{"trigger", {r + "trigger/value"}},
                                                          {"squeeze", {r + "squeeze/click"}},
                                                          {"thumbstick", {r + "trackpad"}},
                                                          {"next_tool", {r + "menu/click"}}});
  t["/interaction_profiles/microsoft/motion_controller"] =
      poses({{"trigger", {r + "trigger/value"}},
             {"squeeze", {r + "squeeze/click"}},
             {"thumbstick", {r + "thumbstick"}},
             {"next_tool", {r + "menu/click"}},
             {"previous_tool", {r + "trackpad/click"}},
             {"layer_stick", {l + "thumbstick"}}});
  return t;
}

Result<void> overlayXrBindings(const std::string& file, XrBindingTable& table) {
  toml::table t;
  try {
    t = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    return badInput(file, std::string(e.description()) + " (line " +
                              std::to_string(e.source().begin.line) + ")");
  }
  auto* profiles = t["profiles"].as_table();
  if (!profiles) return t.empty() ? Result<void>{} : badInput(file, "expected a [profiles] table");
  const auto& names = xrActionNames();
  for (auto&& [profile, node] : *profiles) {
    std::string p(profile.str());
    auto* actions = node.as_table();
    if (p.rfind("/interaction_profiles/", 0) != 0 || !actions)
      return badInput(
          file, "profiles.\"" + p + "\" must be a table named by an /interaction_profiles/ path");
    for (auto&& [action, paths] : *actions) {
      std::string a(action.str());
      if (std::find(names.begin(), names.end(), a) == names.end())
        return badInput(file, "unknown action \"" + a + "\" in profile " + p);
      auto* list = paths.as_array();
      if (!list) return badInput(file, p + "." + a + " must be a list of paths");
      std::vector<std::string> out;
      for (auto&& v : *list) {
        auto s = v.value<std::string>();
        if (!s || s->rfind("/user/", 0) != 0)
          return badInput(file, p + "." + a + ": every path must be a string starting /user/");
        out.push_back(*s);
      }
      table[p][a] = std::move(out);
    }
  }
  return {};
}

Result<XrBindingTable> loadXrBindings(const std::optional<std::string>& userFile) {
  XrBindingTable t = defaultXrBindings();
  std::error_code ec;
  fs::path shipped = fs::path(THINVOL_CONFIG_DIR) / "bindings.toml";
  if (fs::exists(shipped, ec)) TV_TRY(overlayXrBindings(shipped.string(), t));
  if (const char* home = std::getenv("HOME")) {
    fs::path user = fs::path(home) / ".config" / "thinvol" / "bindings.toml";
    if (fs::exists(user, ec)) TV_TRY(overlayXrBindings(user.string(), t));
  }
  if (userFile) {
    if (!fs::is_regular_file(*userFile, ec)) return badInput(*userFile, "no such bindings file");
    TV_TRY(overlayXrBindings(*userFile, t));
  }
  return t;
}

}  // namespace thinvol::app
