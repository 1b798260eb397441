// What the tablet's panel asks, carried out in the XR session: the thin
// view's settings (mode, transfer function, iso, step), the global front /
// back lengths (one undoable change of every vertex), the tool, its sign,
// strength and cone half-angle (degrees), undo / redo of strokes, save, the
// panel's width in metres, "context view", which shows or hides the
// classical-view miniature, and the selection: "select mode" (the trigger
// drags a rectangle on the panel, XrSelection), expand by [d_min, d_max]
// and clear; "crop box" crops the miniature to the selection's M_curv box
// (through XrTabletTargets::setCrop). It shows the frame's wall time and the
// last GPU time. The head is the camera (perspective, inside and reset
// camera do nothing here).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>

#include "Panel.hpp"
#include "XrFrameLoop.hpp"
#include "XrInteraction.hpp"
#include "XrRoomLayers.hpp"
#include "XrTablet.hpp"
#include "interaction/Session.hpp"
#include "renderer/Renderer.hpp"
#include "scene/Annotation.hpp"

namespace thinvol::app {

struct XrTabletTargets {
  gpu::Renderer& renderer;
  Shell& shell;
  std::mutex& shellMutex;
  XrInteraction& interaction;
  XrFrameLoop& loop;
  XrRoomLayers& room;
  interaction::SessionSettings& settings;  // what the session saves (under shellMutex)
  std::function<void()> markDirty;         // an edit to autosave (may be empty)
  std::function<Result<void>()> save;      // the save button (empty: no session)
  glm::dvec3 flatLo, flatHi;               // M_flat's box
  bool verbose = false;
  // The miniature's crop box: the selection's M_curv box while "crop box" is
  // on and a selection exists, else none (the miniature's own crop). Called
  // when that changes (none at the start); may be empty.
  std::function<void(std::optional<Box>)> setCrop;
};

class XrTabletControl {
 public:
  // valueRange: the volume's (the sliders' range); minSpacing in mm.
  XrTabletControl(XrTabletTargets targets, std::pair<double, double> valueRange,
                  double minSpacing);
  // A streamed volume's status line (resident share, MB/s, pending).
  void setStreaming(std::string line) { state_.streaming = std::move(line); }
  // Draws the panel into the tablet and carries out what changed.
  Result<void> frame(XrTablet& tablet, double frameMs, double dt);
  const PanelState& state() const { return state_; }

 private:
  Result<void> applyLengths();
  // Every vertex's slab offset to f(offset), one undo step.
  Result<void> applyOffsets(const std::function<double(double)>& f);
  Result<void> undo(bool redo);
  void applyPanelWidth();
  void applySelection(const PanelActions& a, bool selectModeBefore);

  // The panel's orientation line (PanelState::orientation), renewed when
  // the strokes or the panel's width change.
  void updateOrientation();
  std::unique_ptr<ThinViewAnnotator> annotator_;
  std::optional<std::pair<std::size_t, float>> orientedAt_;  // undo count, panel width

  std::optional<Box> crop_;  // what setCrop was last given
  // What crop_ was computed from: the selection's generation, the toggle,
  // the strokes and the undo count (M_curv's edits).
  struct CropKey {
    std::uint64_t generation;
    bool on;
    std::size_t strokes, undoCount;
    bool operator==(const CropKey&) const = default;
  };
  std::optional<CropKey> cropKey_;

  XrTabletTargets t_;
  PanelState state_;
};

}  // namespace thinvol::app
