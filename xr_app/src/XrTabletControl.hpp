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
#include <utility>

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

// The panel's orientation labels and scale bar (drawAnnotation) over M_flat's
// box [flatLo, flatHi] as a transparent image of kPanelLabelPixels along its
// longer side (at least 64 along the other), and the camera that maps it
// onto the box.
constexpr int kPanelLabelPixels = 1024;
Camera panelLabelCamera(const glm::dvec3& flatLo, const glm::dvec3& flatHi);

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
  // Layer stepping (the tablet's layer -/+ and the left controller): every
  // vertex's slab offset moves by steps x the smallest voxel spacing, one
  // undo step.
  Result<void> stepLayer(int steps);
  // Renews the panel's labels and orientation line after edits (each frame,
  // also while the tablet is not shown; cheap when nothing changed).
  void updateLabels();
  // The labels drawn over the panel, once after each change: the image
  // (empty when they are off or the panel's centre misses M_flat).
  std::optional<ImageRGBA> takePanelLabels() { return std::exchange(pendingLabels_, std::nullopt); }
  // What they say (valid = false while they are off).
  const ViewAnnotation& panelLabels() const { return labels_; }

 private:
  Result<void> applyLengths();
  // Every vertex's slab offset to f(offset), one undo step.
  Result<void> applyOffsets(const std::function<double(double)>& f);
  Result<void> undo(bool redo);
  void applyPanelWidth();
  void applySelection(const PanelActions& a, bool selectModeBefore);

  // The panel's orientation line (PanelState::orientation) and labels,
  // renewed when the strokes or the panel's width change.
  void updateOrientation();
  ViewAnnotation labels_;
  std::optional<ImageRGBA> pendingLabels_;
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
