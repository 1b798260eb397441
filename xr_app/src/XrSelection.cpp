#include "XrSelection.hpp"

#include <algorithm>
#include <cmath>

#include "interaction/Pointer.hpp"

namespace thinvol::app {

namespace {

// The --fit camera's width in pixels: only a scale (selectInRect works in
// continuous pixel coordinates), large so its pixels are far below M_flat's
// vertex spacing.
constexpr int kFitWidth = 4096;

Camera fitCamera(const Shell& shell) {
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  return Camera::fit(lo, hi, kFitWidth, Camera::fitHeight(lo, hi, kFitWidth));
}

}  // namespace

XrSelection::XrSelection(Shell& shell)
    : shell_(shell),
      base_(shell.overlay.empty() ? std::vector<glm::vec4>(shell.vertexCount(), glm::vec4(0.0f))
                                  : shell.overlay),
      mask_(shell.vertexCount(), 0),
      fit_(fitCamera(shell)) {}

std::optional<glm::dvec3> XrSelection::hitOnPanel(const XrHandPose& aim,
                                                  const glm::dmat4& T_local_flat) {
  if (!aim.valid) return std::nullopt;
  return interaction::hitPlaneZ0(interaction::pointerFromPose(
      glm::inverse(T_local_flat), aim.pose.position, aim.pose.orientation * glm::dvec3(0, 0, -1)));
}

void XrSelection::selectRect() {
  const glm::dvec4 rect(start_.x, start_.y, current_.x, current_.y);
  rect_ = rect;
  // The same rectangle selects the same vertices: a held trigger that does
  // not move, and the release after the last frame of a drag, keep the mask.
  if (maskRect_ == rect) return;
  // The --fit camera looks along -z: its projection is an affine map of x
  // and y alone, so the hits' pixels bound exactly the vertices whose xy
  // lies between the hits'.
  const glm::dvec2 pa = fit_.project(glm::dvec3(rect.x, rect.y, 0.0));
  const glm::dvec2 pb = fit_.project(glm::dvec3(rect.z, rect.w, 0.0));
  setMask(interaction::selectInRect(shell_, fit_, {pa.x, pa.y, pb.x, pb.y}));
  maskRect_ = rect;
}

void XrSelection::update(const XrInputState& in, const glm::dmat4& T_local_flat) {
  const bool wasPressed = pressed_;
  pressed_ = pressed_ ? in.trigger >= 0.4f : in.trigger > 0.5f;
  const std::optional<glm::dvec3> hit = hitOnPanel(in.rightAim, T_local_flat);
  if (pressed_ && !wasPressed && hit) {
    dragging_ = true;
    start_ = current_ = *hit;
    startLocal_ = currentLocal_ = glm::dvec3(T_local_flat * glm::dvec4(*hit, 1.0));
  }
  if (!dragging_) return;
  if (hit) {
    current_ = *hit;
    currentLocal_ = glm::dvec3(T_local_flat * glm::dvec4(*hit, 1.0));
  }
  if (!pressed_) {
    endDrag();
    return;
  }
  // Live feedback: the vertices inside the rectangle so far.
  selectRect();
}

void XrSelection::endDrag() {
  if (!dragging_) return;
  dragging_ = false;
  if (glm::length(currentLocal_ - startLocal_) < kClickMetres) {
    clear();
    return;
  }
  selectRect();
}

void XrSelection::clear() {
  rect_.reset();
  maskRect_.reset();
  setMask(interaction::SelectionMask(shell_.vertexCount(), 0));
}

void XrSelection::expand(double dMin, double dMax) {
  if (count_ == 0) return;
  maskRect_.reset();  // the mask is no longer the rectangle's
  setMask(interaction::expandSelection(shell_, mask_, dMin, dMax));
}

std::optional<Box> XrSelection::box() const {
  return interaction::selectionBox(shell_, mask_);
}

void XrSelection::setMask(interaction::SelectionMask mask) {
  // One pass: the changed range and the new count.
  std::uint32_t lo = UINT32_MAX, hi = 0;
  std::size_t count = 0;
  for (std::uint32_t v = 0; v < mask.size(); ++v) {
    count += mask[v] != 0;
    if (mask[v] != mask_[v]) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (lo > hi) return;
  mask_ = std::move(mask);
  count_ = count;
  ++generation_;
  if (shell_.overlay.empty()) shell_.overlay = base_;
  // Every vertex of the range is rewritten (the brush feedback takes the
  // whole range as its new base).
  for (std::uint32_t v = lo; v <= hi; ++v)
    shell_.overlay[v] = mask_[v] ? kSelected + (1.0f - kSelected.a) * base_[v] : base_[v];
  dirtyLo_ = std::min(dirtyLo_, lo);
  dirtyHi_ = std::max(dirtyHi_, hi);
}

XrSelection::Range XrSelection::takeChanged() {
  if (dirtyLo_ > dirtyHi_) return {};
  const Range r{dirtyLo_, dirtyHi_ - dirtyLo_ + 1};
  dirtyLo_ = UINT32_MAX;
  dirtyHi_ = 0;
  return r;
}

}  // namespace thinvol::app
