// Dear ImGui in the desktop window: the context, Debian's GLFW and Vulkan
// backends (linked from libimgui.a, unmodified), the descriptor pool and the
// font upload. The panel itself (Panel.hpp) only needs the ImGui context.
#pragma once

#include <vulkan/vulkan.h>

#include "DesktopSwapchain.hpp"
#include "DesktopWindow.hpp"
#include "renderer/Device.hpp"

namespace thinvol::app {

class DesktopImGui {
 public:
  DesktopImGui(const DesktopWindow& window, const gpu::Device& device,
               const DesktopSwapchain& swapchain);
  ~DesktopImGui();
  DesktopImGui(const DesktopImGui&) = delete;
  DesktopImGui& operator=(const DesktopImGui&) = delete;

  void setMinImageCount(std::uint32_t n);
  void newFrame();  // then draw with ImGui::...
  // ImGui::Render() and the draw data recorded inside the panel pass, after
  // clearing clear (the part of the image the view does not cover) to
  // opaque black; an empty rectangle clears nothing.
  void render(VkCommandBuffer cmd, VkRenderPass pass, VkFramebuffer framebuffer, VkExtent2D extent,
              VkRect2D clear);

 private:
  const gpu::Device& device_;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
};

}  // namespace thinvol::app
