// Numbers in the text headers we check ourselves (MetaImage, PLY): a count
// is decimal digits only, at most `max`. Private to scene.
#pragma once

#include <cctype>
#include <cstdint>
#include <string>

namespace thinvol::detail {

inline bool wholeNumber(const std::string& s, std::uint64_t max, std::uint64_t& out) {
  if (s.empty() || s.size() > 19) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  out = std::stoull(s);
  return out <= max;
}

}  // namespace thinvol::detail
