#include "scene/RenderParams.hpp"

namespace thinvol {

std::string_view toString(RenderMode m) {
  switch (m) {
    case RenderMode::Dvr:
      return "dvr";
    case RenderMode::Iso:
      return "iso";
    case RenderMode::IsoDistance:
      return "iso-distance";
    case RenderMode::Mip:
      return "mip";
  }
  return "?";
}

std::optional<RenderMode> parseRenderMode(std::string_view s) {
  for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso, RenderMode::IsoDistance, RenderMode::Mip})
    if (s == toString(m)) return m;
  return std::nullopt;
}

}  // namespace thinvol
