// What stands in the room besides the panel, as OpenXR quad layers (each
// with its own swapchain, composited by the runtime): a floor grid on the
// STAGE floor (LOCAL 1.6 m down without STAGE), and a picture of the
// classical view (the volume with M_curv and the crop box) on a stand
// beside the panel — a first world-in-miniature: flat, re-rendered after
// each stroke, not yet a 3-D miniature. The tablet (Dear ImGui) is XrTablet.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "XrEyeCamera.hpp"
#include "XrEyeUpload.hpp"
#include "XrInput.hpp"
#include "XrProgram.hpp"
#include "XrSwapchains.hpp"
#include "interaction/Tools.hpp"
#include "scene/Image.hpp"

namespace thinvol::app {

// One quad layer and its swapchain; the runtime shows the last image set.
class XrQuadLayer {
 public:
  XrQuadLayer(const XrProgram& program, int width, int height);
  // image: premultiplied, width x height; stored with its alpha.
  void setImage(XrEyeUpload& upload, const ImageRGBA& image);
  bool hasImage() const { return hasImage_; }
  // The layer for this frame: centre pose in `space`, size in metres. The
  // pointer stays valid until the next call.
  XrCompositionLayerBaseHeader* layer(XrSpace space, const EyePose& pose, glm::dvec2 size);

 private:
  XrSwapchains swapchain_;
  XrCompositionLayerQuad quad_{};  // filled by layer()
  bool hasImage_ = false;
};

// A grid of lines every 0.25 m on a transparent background, `metres` wide.
ImageRGBA floorGridImage(int pixels, double metres);

// The laser: a bright core across the width, fading out along the length.
ImageRGBA laserImage(int width, int height);

class XrRoomLayers {
 public:
  explicit XrRoomLayers(const XrProgram& program);
  void setMiniature(XrEyeUpload& upload, const ImageRGBA& image);
  // The tablet's "context view" checkbox shows or hides the miniature.
  void setMiniatureVisible(bool on) { miniatureVisible_ = on; }
  // Appends the floor and the miniature (beside the panel placed by
  // T_local_flat, whose M_flat box is [flatLo, flatHi]).
  void append(const glm::dmat4& T_local_flat, const glm::dvec3& flatLo, const glm::dvec3& flatHi,
              std::vector<XrCompositionLayerBaseHeader*>& layers);
  void uploadFloor(XrEyeUpload& upload);
  // The laser ray of the right aim pose: a thin quad from the controller to
  // where the ray meets the panel's plane (2 m long when it misses), turned
  // about its axis to face the head.
  void appendLaser(XrEyeUpload& upload, const XrHandPose& rightAim, const glm::dmat4& T_local_flat,
                   const glm::dvec3& headLocal, std::vector<XrCompositionLayerBaseHeader*>& layers);

  static constexpr int kMiniaturePixels = 256;

 private:
  const XrProgram& program_;
  XrQuadLayer floor_, miniature_, laser_;
  bool floorUploaded_ = false;
  bool miniatureVisible_ = true;
};

}  // namespace thinvol::app
