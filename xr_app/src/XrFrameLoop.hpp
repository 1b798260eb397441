// The frame loop of `thinvol xr`: events, input, interaction, and per frame
// xrWaitFrame → xrBeginFrame → (when shouldRender) locate the views, render
// both eyes in M_flat's frame in one multiview frame straight into the
// eyes' swapchain images (Renderer::renderFrame with external images) →
// xrEndFrame with one projection layer (and the layers of `extraLayers`).
// The frame carries the world-in-miniature (gpu::Frame::miniature): the
// classical view of the volume on a pedestal beside the panel, fixed in the
// room (miniaturePlacement), drawn depth-correct in both eyes.
// --capture writes the eyes and views.json (the poses, fields of view,
// cameras, the panel placement and the miniature a test needs to reproduce
// the frame, the selection and the panel's labels).
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "XrBrushFeedback.hpp"
#include "XrEyeUpload.hpp"
#include "XrInput.hpp"
#include "XrInteraction.hpp"
#include "XrProgram.hpp"
#include "XrRoomLayers.hpp"
#include "XrSwapchains.hpp"
#include "renderer/Renderer.hpp"
#include "scene/Annotation.hpp"

namespace thinvol::app {

struct XrLoopOptions {
  int frames = 0;       // > 0: request exit after this many rendered frames
  std::string capture;  // folder for left.png, right.png, views.json ("" none)
  bool verbose = false, quiet = false;
  // Set from a signal handler (SIGINT, SIGTERM): end the session as the
  // runtime would, so the session is saved.
  const std::atomic<bool>* stop = nullptr;
};

struct XrLoopStats {
  int rendered = 0, total = 0;   // frames with shouldRender, all frames
  std::vector<double> frameMs;   // wall time between xrWaitFrame returns
  std::vector<double> renderMs;  // both eyes: render into the swapchains, end frame
  std::vector<double> gpuMs;     // the frames rendered (not reused): GPU timestamps
  int reused = 0;                // frames whose inputs were unchanged (image reused)
  int toolChanges = 0;
};

class XrFrameLoop {
 public:
  // The tablet's hook: called each rendered frame after the projection
  // layer is built; append composition layers (e.g. an XrCompositionLayerQuad
  // at the left grip pose with its own swapchain) that live until xrEndFrame.
  using ExtraLayers =
      std::function<void(XrTime, const XrInputState&, std::vector<XrCompositionLayerBaseHeader*>&)>;

  XrFrameLoop(XrProgram& program, gpu::Renderer& renderer, XrSwapchains& swapchains, XrInput& input,
              XrInteraction& interaction, Shell& shell, const RenderParams& params,
              std::mutex& shellMutex, std::function<void()> onEdit);

  void addExtraLayers(ExtraLayers f) { extraLayers_.push_back(std::move(f)); }
  // Called on each frame's input before the interaction sees it (the
  // tablet takes the trigger while the pointer is on it).
  void setInputFilter(std::function<void(XrInputState&)> f) { inputFilter_ = std::move(f); }
  // Called with the left eye's swapchain image (COLOR_ATTACHMENT_OPTIMAL,
  // to be left so) after each rendered frame, before it is released.
  using Mirror = std::function<void(VkImage, VkFormat, int, int)>;
  void setMirror(Mirror f) { mirror_ = std::move(f); }
  // The thin view's settings (the tablet changes them).
  const RenderParams& params() const { return params_; }
  void setParams(const RenderParams& p) { params_ = p; }
  // The world-in-miniature: the volume whose box it shows (call once; none:
  // no miniature), whether it is shown (the tablet's "context view") and
  // the crop box of its classical view (the session's; XR ROI selection).
  // The volume's box of voxel centres (physical, axis-aligned bounds).
  void setMiniatureBox(const glm::dvec3& lo, const glm::dvec3& hi);
  void setMiniatureVisible(bool on) { miniatureVisible_ = on; }
  bool miniatureVisible() const { return miniatureVisible_; }
  void setMiniatureCrop(std::optional<Box> crop) { miniatureCrop_ = std::move(crop); }
  // The labels drawn over the panel (XrRoomLayers::setPanelLabels), for
  // --capture: views.json's panel_labels and panel_labels.png.
  void setPanelLabels(const ViewAnnotation& labels, const ImageRGBA& image) {
    panelLabels_ = labels;
    panelLabelsImage_ = image;
  }
  // The last whole frame's wall time (ms; 0 before the second frame).
  double lastFrameMs() const { return lastFrameMs_; }
  // The eyes' cameras of the last rendered frame (M_flat's frame), empty
  // before the first.
  const std::vector<Camera>& eyeCameras() const { return eyeCameras_; }
  // The last rendered frame's GPU time (ms, timestamps; -1 before one).
  double lastGpuMs() const { return lastGpuMs_; }
  // The mean of this frame's eye positions in LOCAL (for billboards).
  glm::dvec3 headPosition() const { return head_; }
  // Runs until the session exits or is lost; the stats so far.
  Result<XrLoopStats> run(const XrLoopOptions& options);

 private:
  Result<void> renderFrame(const XrFrameState& fs, const XrInputState& in, bool capture,
                           const XrLoopOptions& o, XrLoopStats& stats);
  Result<void> writeCapture(const std::string& dir, const XrFrameState& fs, const XrInputState& in,
                            const XrLoopStats& stats) const;
  // The frame's miniature (empty when hidden or without a volume); places
  // it on the first call and again when STAGE is first located (the floor:
  // STAGE located in LOCAL at `time`, tried on every call until it is).
  std::optional<gpu::Miniature> miniature(XrTime time, const glm::dmat4& T_flat_local);

  XrProgram& program_;
  gpu::Renderer& renderer_;
  XrSwapchains& swapchains_;
  XrInput& input_;
  XrInteraction& interaction_;
  Shell& shell_;
  XrBrushFeedback feedback_;
  RenderParams params_;
  std::mutex& shellMutex_;
  std::function<void()> onEdit_;
  std::vector<ExtraLayers> extraLayers_;
  std::function<void(XrInputState&)> inputFilter_;
  Mirror mirror_;
  std::size_t lastLayerCount_ = 0;
  std::optional<glm::dvec3> miniatureBoxLo_, miniatureBoxHi_;  // the volume's box (physical)
  std::optional<MiniaturePlacement> miniaturePlace_;
  std::optional<double> stageFloorY_;  // STAGE's floor in LOCAL, once located
  bool miniatureVisible_ = true;
  std::optional<Box> miniatureCrop_;
  ViewAnnotation panelLabels_;
  ImageRGBA panelLabelsImage_;
  std::optional<gpu::Miniature> lastMiniature_;  // the last rendered frame's, for --capture
  glm::dvec3 head_{0.0};
  double lastFrameMs_ = 0.0;
  std::vector<Camera> eyeCameras_;
  double lastGpuMs_ = -1.0;
  bool paintingReported_ = false;  // "xr: painting" said for this stroke
  XrEyeUpload upload_;             // the --capture read-back
  // The last rendered frame, for --capture.
  std::vector<XrView> views_;
  std::vector<EyeRender> eyes_;
  std::vector<ImageRGBA> captured_;
};

}  // namespace thinvol::app
