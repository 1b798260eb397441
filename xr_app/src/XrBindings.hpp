// Suggested controller bindings (spec §5) per interaction profile: the
// built-in table, overlaid by config/bindings.toml, the user's
// ~/.config/thinvol/bindings.toml and --bindings FILE (a profile's action
// listed there replaces that action's built-in paths; an empty list unbinds).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "scene/Result.hpp"

namespace thinvol::app {

// The actions of the XR app, by their names in bindings.toml.
inline const std::vector<std::string>& xrActionNames() {
  static const std::vector<std::string> names = {
      "aim_pose",      "grip_pose",    "trigger",         "squeeze",    "thumbstick",
      "next_tool",     "previous_tool", "layer_deeper",   "layer_shallower", "layer_stick"};
  return names;
}

// profile path ("/interaction_profiles/valve/index_controller") -> action
// name -> binding paths.
using XrBindingTable = std::map<std::string, std::map<std::string, std::vector<std::string>>>;

XrBindingTable defaultXrBindings();
// Bad input (one line naming the file) for a file that does not parse, an
// unknown action, a profile not under /interaction_profiles/ or a path not
// under /user/.
Result<void> overlayXrBindings(const std::string& file, XrBindingTable& table);
Result<XrBindingTable> loadXrBindings(const std::optional<std::string>& userFile);

}  // namespace thinvol::app
