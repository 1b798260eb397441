// What the controllers do to the scene (spec §5), without OpenXR types:
// right squeeze grabs the panel (it follows the grip rigidly while held),
// right aim + trigger paints with the current tool (pressure = trigger
// value, the cone's apex at the controller, in M_flat's frame), thumbstick
// x/y scale strength/size, A/B step through the tools. One trigger press is
// one undoable stroke. In select mode (the tablet's toggle) the trigger does
// not paint: it drags the selection rectangle of XrSelection instead.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "XrInput.hpp"
#include "XrSelection.hpp"
#include "interaction/Brush.hpp"
#include "interaction/Tools.hpp"
#include "interaction/UndoStack.hpp"
#include "scene/Shell.hpp"

namespace thinvol::app {

// The tools A/B step through: each ray-length tool and the vertex move with
// both signs (red: increase, blue: decrease), then smooth.
const std::vector<interaction::ToolSettings>& xrToolCycle();

class XrInteraction {
 public:
  XrInteraction(Shell& shell, const interaction::BrushIndex& index,
                const interaction::ToolSettings& start, const glm::dmat4& T_local_flat);

  struct Update {
    // Vertex range whose per-vertex data changed ([first, first + count)).
    std::uint32_t first = 0, count = 0;
    bool movedVertices = false;  // M_curv moved: face normals changed too
    bool edited() const { return count > 0; }
  };
  // One frame of input, dt seconds after the previous one.
  Update update(const XrInputState& in, double dt);
  // Ends a stroke in progress (exit).
  void finishStroke();

  const glm::dmat4& T_local_flat() const { return T_local_flat_; }
  const glm::dmat4& initialT_local_flat() const { return initial_; }
  const interaction::ToolSettings& tool() const { return tool_; }
  // The tablet: the tool (A/B continue the cycle from it) and the panel's
  // placement (its width).
  void setTool(const interaction::ToolSettings& t);
  void setT_local_flat(const glm::dmat4& T) { T_local_flat_ = T; }
  // Select mode: the trigger selects (XrSelection) instead of painting; a
  // stroke in progress ends when it begins, a drag when it ends.
  void setSelectMode(bool on);
  bool selectMode() const { return selectMode_; }
  XrSelection& selection() { return selection_; }
  const XrSelection& selection() const { return selection_; }
  bool grabbing() const { return grabbing_; }
  bool painting() const { return painting_; }
  // The brush pointer in M_flat's frame while the aim pose is valid (none
  // in select mode: no brush circle).
  std::optional<interaction::PointerRay> pointer() const { return pointer_; }
  interaction::UndoStack& undo() { return undo_; }
  const interaction::BrushIndex& index() const { return index_; }
  std::size_t strokes() const { return strokes_; }

 private:
  Shell& shell_;
  const interaction::BrushIndex& index_;
  interaction::ToolSettings tool_;
  std::size_t toolIndex_ = 0;
  glm::dmat4 T_local_flat_, initial_;
  glm::dmat4 T_grip_flat_{1.0};
  bool grabbing_ = false, painting_ = false, selectMode_ = false;
  XrSelection selection_;
  std::optional<interaction::PointerRay> pointer_;
  interaction::ChangeSet stroke_;
  interaction::UndoStack undo_;
  std::size_t strokes_ = 0;
};

}  // namespace thinvol::app
