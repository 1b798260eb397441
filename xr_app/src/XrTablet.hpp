// The tablet (spec §5, issue 5): the desktop's control panel (Panel.hpp) in
// its own Dear ImGui context, drawn with Debian's ImGui Vulkan backend into
// the swapchain of a quad layer held at the left grip pose. The right aim
// ray's hit on the quad is ImGui's mouse and the trigger its left button;
// while the ray is on the tablet (or a press that began there is held) the
// trigger does not paint.
#pragma once

#include <optional>
#include <vector>

#include <vulkan/vulkan.h>
#include <glm/glm.hpp>

#include "Panel.hpp"
#include "XrInput.hpp"
#include "XrProgram.hpp"
#include "XrSwapchains.hpp"
#include "renderer/Device.hpp"

struct ImGuiContext;

namespace thinvol::app {

// The tablet's size and place (pure math, tests reproduce it).
struct XrTabletGeometry {
  static constexpr int kPixelsX = 400, kPixelsY = 600;
  static constexpr double kWidthM = 0.2, kHeightM = 0.3;
  // The quad's centre pose in LOCAL: above the left grip, tilted towards
  // the face.
  static EyePose pose(const EyePose& leftGrip);
  // Where the ray (origin, unit direction, LOCAL) meets the quad, in pixels
  // (x right, y down, (0, 0) the top-left corner); none when it misses.
  static std::optional<glm::dvec2> hit(const EyePose& tablet, const glm::dvec3& origin,
                                       const glm::dvec3& direction);
};

class XrTablet {
 public:
  XrTablet(const XrProgram& program, const gpu::Device& device);
  ~XrTablet();
  XrTablet(const XrTablet&) = delete;
  XrTablet& operator=(const XrTablet&) = delete;

  // Before the interaction sees the input: the pointer on the tablet (if
  // the left grip and right aim are tracked); the trigger is taken from
  // `in` while it belongs to the tablet.
  void takePointer(XrInputState& in);
  bool pointerOnTablet() const { return mouse_.has_value(); }
  // Draws the panel into the next swapchain image (dt seconds since the
  // last draw) and returns what was asked; state is updated by the widgets.
  PanelActions draw(PanelState& state, double dt);
  // The quad layer at the left grip (valid until the next call).
  XrCompositionLayerBaseHeader* layer(const XrHandPose& leftGrip);

 private:
  void createTargets();

  const XrProgram& program_;
  const gpu::Device& device_;
  XrSwapchains swapchain_;
  VkRenderPass pass_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  std::vector<VkImageView> views_;
  std::vector<VkFramebuffer> framebuffers_;
  ImGuiContext* context_ = nullptr;
  Panel panel_;
  std::optional<glm::dvec2> mouse_;
  bool button_ = false;    // the trigger, as ImGui's left button
  bool captured_ = false;  // a press that began on the tablet is held
  XrCompositionLayerQuad quad_{};
};

}  // namespace thinvol::app
