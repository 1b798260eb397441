// What stands in the room besides the panel, as OpenXR quad layers (each
// with its own swapchain, composited by the runtime): a floor grid on the
// STAGE floor (LOCAL 1.6 m down without STAGE), the panel's orientation
// labels and scale bar (a transparent quad over M_flat's box) and the laser. The
// world-in-miniature (the classical view of the volume on a pedestal beside
// the panel) is drawn in the eye views themselves, depth-correct
// (gpu::Frame::miniature, set by XrFrameLoop); miniaturePlacement says
// where it stands. The tablet (Dear ImGui) is XrTablet.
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
#include "scene/RenderParams.hpp"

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

// Where the world-in-miniature stands in LOCAL (pure: no OpenXR types).
struct MiniaturePlacement {
  glm::dmat4 T_local_volume{1.0};  // volume mm -> LOCAL m, a similarity
  std::optional<Box> pedestal;     // volume coordinates (mm); none: no room under the box
};
// The volume's box [boxLo, boxHi] (physical, axis-aligned: the voxel-centre
// box's bounds) with its z axis up (LOCAL +y, volume x along LOCAL +x),
// scaled to kMiniatureSize across its largest extent, centred
// kMiniatureRight right of the panel's right edge (the panel placed by
// T_local_flat, M_flat's box [flatLo, flatHi]) and kMiniatureDrop below the
// panel's centre; the pedestal below it, from the floor (LOCAL y = floorY)
// up to kPedestalGap below the box, 80% of its footprint (none when the
// box's bottom is less than kPedestalGap above the floor).
constexpr double kMiniatureSize = 0.35, kMiniatureRight = 0.5, kMiniatureDrop = 0.35;
constexpr double kPedestalGap = 0.01;
MiniaturePlacement miniaturePlacement(const glm::dvec3& boxLo, const glm::dvec3& boxHi,
                                      const glm::dmat4& T_local_flat, const glm::dvec3& flatLo,
                                      const glm::dvec3& flatHi, double floorY);

// The quad over the panel: M_flat's box [flatLo, flatHi] (its plane z = 0)
// placed by T_local_flat (a similarity), its x right and y up as M_flat's;
// size in metres.
struct PanelOverlayPlace {
  EyePose pose;
  glm::dvec2 size{0.0};
};
PanelOverlayPlace panelOverlayPlace(const glm::dmat4& T_local_flat, const glm::dvec3& flatLo,
                                    const glm::dvec3& flatHi);

class XrRoomLayers {
 public:
  explicit XrRoomLayers(const XrProgram& program);
  // Appends the floor grid.
  void append(std::vector<XrCompositionLayerBaseHeader*>& layers);
  void uploadFloor(XrEyeUpload& upload);
  // The panel's labels (premultiplied, transparent around the text; an
  // empty image hides them). The quad's swapchain is made at the first
  // image's size; every later image must have that size.
  void setPanelLabels(XrEyeUpload& upload, const ImageRGBA& image);
  bool panelLabelsShown() const { return panelLabelsShown_; }
  // Appends the labels' quad over the panel while an image is set.
  void appendPanelLabels(const glm::dmat4& T_local_flat, const glm::dvec3& flatLo,
                         const glm::dvec3& flatHi,
                         std::vector<XrCompositionLayerBaseHeader*>& layers);
  // The laser ray of the right aim pose: a thin quad from the controller to
  // where the ray meets the panel's plane (2 m long when it misses), turned
  // about its axis to face the head.
  void appendLaser(XrEyeUpload& upload, const XrHandPose& rightAim, const glm::dmat4& T_local_flat,
                   const glm::dvec3& headLocal, std::vector<XrCompositionLayerBaseHeader*>& layers);

 private:
  const XrProgram& program_;
  XrQuadLayer floor_, laser_;
  std::unique_ptr<XrQuadLayer> panelLabels_;
  bool floorUploaded_ = false, panelLabelsShown_ = false;
};

}  // namespace thinvol::app
