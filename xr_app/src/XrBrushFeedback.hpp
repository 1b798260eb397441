// The paper's brush feedback (Sect. 5.2) drawn on the panel: where the cone
// meets M_flat, a white circle fading inwards from its rim, with a red
// (increasing) or blue (decreasing) portion of the rim proportional to the
// effective strength. Written into the per-vertex overlay the thin view
// composites (Shell::overlay), over whatever overlay the user chose, so it
// is as sharp as M_flat's vertex spacing.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "interaction/Brush.hpp"
#include "interaction/Tools.hpp"
#include "scene/Shell.hpp"

namespace thinvol::app {

class XrBrushFeedback {
 public:
  // Keeps the shell's current overlay as the base to draw over.
  explicit XrBrushFeedback(Shell& shell);

  // Redraws for this frame's pointer (none: erase). Returns the vertex range
  // whose overlay changed ([first, first + count), count 0: nothing), for
  // Renderer::updateShellVertices.
  struct Range {
    std::uint32_t first = 0, count = 0;
  };
  Range update(const interaction::BrushIndex& index,
               const std::optional<interaction::PointerRay>& pointer,
               const interaction::ToolSettings& tool, double pressure);

  // The overlay of [first, first + count) was rewritten by its owner (the
  // selection): it is the base from now on (count 0: nothing).
  void setBase(std::uint32_t first, std::uint32_t count);

  // The portion of the rim in colour for an effective strength (mm/s):
  // strength / 10, at most the whole rim.
  static double strengthFraction(double strength);

 private:
  Shell& shell_;
  std::vector<glm::vec4> base_;
  std::vector<std::uint32_t> drawn_;  // vertices whose overlay is not the base
};

}  // namespace thinvol::app
