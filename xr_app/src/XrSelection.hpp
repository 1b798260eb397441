// ROI selection in XR (paper Sect. 4.3 / 5.2, the desktop's right drag): in
// select mode the right trigger drags a rectangle on the panel instead of
// painting. The aim ray's hits on M_flat's plane (z = 0 in M_flat's frame)
// at the press and while the trigger is held are the rectangle's corners in
// M_flat's xy; the selected vertices are those of M_flat inside it, by the
// one selection rule of the app (interaction::selectInRect) through the
// orthographic `--fit` camera of M_flat, where the two hits project to the
// rectangle's corners. The overlay shows the vertices inside while dragging;
// a release less than kClickMetres from the press (a click) clears.
//
// The selection's highlight is composed over the shell's overlay as it was
// when this was made (the user's --overlay); the frame loop takes the range
// rewritten (takeChanged), uploads it, and gives it to XrBrushFeedback as its
// new base, so the brush circle draws over the selection and restores it.
// No OpenXR types: tests drive it with plain XrInputState values.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "XrInput.hpp"
#include "interaction/Selection.hpp"
#include "scene/Camera.hpp"
#include "scene/Shell.hpp"

namespace thinvol::app {

class XrSelection {
 public:
  // A press and release closer than this on the panel (LOCAL metres) clear.
  static constexpr double kClickMetres = 0.005;
  // The highlight: the desktop's translucent yellow, premultiplied.
  static constexpr glm::vec4 kSelected{0.40f, 0.32f, 0.0f, 0.40f};

  explicit XrSelection(Shell& shell);

  // One frame of select mode: the trigger (pressed above 0.5, released
  // below 0.4) and the right aim against the panel placed by T_local_flat.
  void update(const XrInputState& in, const glm::dmat4& T_local_flat);
  // Select mode ended (or the panel was grabbed): a drag in progress ends
  // as if released where it is.
  void endDrag();
  bool dragging() const { return dragging_; }

  // The tablet's buttons.
  void clear();
  // interaction::expandSelection: adds the M_curv vertices at a distance in
  // [dMin, dMax] mm from the selection.
  void expand(double dMin, double dMax);

  const interaction::SelectionMask& mask() const { return mask_; }
  std::size_t count() const { return count_; }
  // The last drag's rectangle in M_flat's xy: (x0, y0, x1, y1), corners in
  // the order of press and release (none after a clear).
  std::optional<glm::dvec4> rect() const { return rect_; }
  // The selection's M_curv box (interaction::selectionBox; none if empty):
  // the classical view's crop box.
  std::optional<Box> box() const;
  // Bumped on every change of the mask (the tablet re-crops on it).
  std::uint64_t generation() const { return generation_; }

  // The overlay range rewritten since the last call ([first, first + count),
  // count 0: none): every vertex in it holds its base composed with the
  // highlight.
  struct Range {
    std::uint32_t first = 0, count = 0;
  };
  Range takeChanged();

  // Where the aim ray meets M_flat's plane z = 0, in M_flat's frame (none
  // when it is invalid, parallel to the plane or points away from it).
  static std::optional<glm::dvec3> hitOnPanel(const XrHandPose& aim,
                                              const glm::dmat4& T_local_flat);

 private:
  // The mask becomes the vertices of M_flat in the rectangle with corners
  // start_ and current_ (M_flat's xy): selectInRect through the --fit
  // camera of M_flat's box; nothing is computed when the rectangle is the
  // one the mask already holds.
  void selectRect();
  void setMask(interaction::SelectionMask mask);

  Shell& shell_;
  std::vector<glm::vec4> base_;
  interaction::SelectionMask mask_;
  std::size_t count_ = 0;
  std::optional<glm::dvec4> rect_;
  std::optional<glm::dvec4> maskRect_;  // the rectangle mask_ holds (none: not one)
  Camera fit_;                          // M_flat's --fit camera (M_flat never changes)
  std::uint64_t generation_ = 0;
  bool pressed_ = false, dragging_ = false;
  glm::dvec3 start_{0.0}, current_{0.0};  // M_flat's frame
  glm::dvec3 startLocal_{0.0}, currentLocal_{0.0};
  std::uint32_t dirtyLo_ = UINT32_MAX, dirtyHi_ = 0;
};

}  // namespace thinvol::app
