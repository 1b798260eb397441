// The TOML files we read through toml++: the render settings
// (config/render.toml's schema: ranges, TF presets) and the controller
// bindings (profiles, actions, paths). Byte 0 picks which; the rest is the
// file, given as the user's --config / --bindings file.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "Config.hpp"
#include "FuzzScratch.hpp"
#include "XrBindings.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::filesystem::path file = thinvol::fuzz::freshScratch() / "user.toml";
  thinvol::fuzz::writeFile(file, std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  if (data[0] & 1) {
    thinvol::app::XrBindingTable t = thinvol::app::defaultXrBindings();
    (void)thinvol::app::overlayXrBindings(file.string(), t);
  } else {
    (void)thinvol::app::loadRenderConfig(file.string());
  }
  return 0;
}
