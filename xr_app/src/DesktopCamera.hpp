// The desktop view's camera controller: orbit about the target, pan in the
// view plane, zoom (dolly for perspective, extent for orthographic), the
// perspective/orthographic toggle and the inside view (the same framing seen
// from the other side of M_flat, like `--backface`). It starts from the
// camera resolveView gives for the same options, so the first frame equals
// `thinvol render` with those options.
#pragma once

#include "scene/Camera.hpp"

namespace thinvol::app {

class DesktopCamera {
 public:
  DesktopCamera() = default;
  // inside: the start camera already looks from -z (--backface).
  explicit DesktopCamera(const Camera& start, bool inside = false)
      : start_(start), camera_(start), inside_(inside), startInside_(inside) {}

  const Camera& camera() const { return camera_; }
  void reset();
  // The view area changed size: keep the vertical extent, adapt the width.
  void resize(int width, int height);
  // Mouse deltas in pixels.
  void orbit(double dx, double dy);
  void pan(double dx, double dy);
  void zoom(double steps);  // wheel steps; > 0 closer
  void setPerspective(bool perspective);
  // Mirrors the eye through the plane through the target normal to z.
  void setInside(bool inside);
  bool inside() const { return inside_; }

 private:
  Camera start_, camera_;
  bool inside_ = false, startInside_ = false;
};

}  // namespace thinvol::app
