// The desktop's screenshots (--screenshot, --screenshot-window): copies of
// the swapchain image into host buffers, recorded into the frame's command
// buffer, so that what is saved is what the window shows.
//
// The 3-D view itself is written into the swapchain image by the renderer
// (Renderer::renderFrame with the image as an ExternalImage of the view's
// size: the view is the image's top-left corner). Its bytes are round(255 v)
// per channel, alpha 255, on a UNORM and (pre-decoded by the renderer) on
// an sRGB swapchain alike: exactly what `thinvol render --opaque` writes to
// its PNG. B8G8R8A8 and R8G8B8A8 differ only in the byte order here.
#pragma once

#include <cstdint>

#include <vulkan/vulkan.h>

#include "renderer/Device.hpp"
#include "scene/Image.hpp"

namespace thinvol::app {

class DesktopReadback {
 public:
  DesktopReadback(const gpu::Device& device, VkFormat swapchainFormat);
  ~DesktopReadback();
  DesktopReadback(const DesktopReadback&) = delete;
  DesktopReadback& operator=(const DesktopReadback&) = delete;

  // Records a copy of the view region (the top-left view.width x view.height
  // of image, in COLOR_ATTACHMENT_OPTIMAL after the renderer's pass, left
  // so) for readBackView(), once the frame finished.
  void recordView(VkCommandBuffer cmd, VkImage image, VkExtent2D view);
  // The view region as the swapchain image held it (premultiplied, alpha 1).
  ImageRGBA readBackView() const { return toImage(view_, viewWidth_, viewHeight_); }
  // Records, after the panel pass (image in PRESENT_SRC_KHR, left so), a copy
  // of the whole window (view, panel and outlines) for readBackWindow().
  void recordWindow(VkCommandBuffer cmd, VkImage image, VkExtent2D extent);
  ImageRGBA readBackWindow() const { return toImage(window_, windowWidth_, windowHeight_); }

 private:
  struct HostBuffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    std::uint8_t* mapped = nullptr;
    VkDeviceSize size = 0;
  };
  void ensure(HostBuffer& b, VkDeviceSize size, const char* name);
  void release(HostBuffer& b);
  // image (in layout, last written at srcStage/srcAccess) -> b, then back to layout.
  void record(VkCommandBuffer cmd, VkImage image, VkImageLayout layout,
              VkPipelineStageFlags srcStage, VkAccessFlags srcAccess, VkExtent2D extent,
              HostBuffer& b);
  ImageRGBA toImage(const HostBuffer& b, int width, int height) const;

  const gpu::Device& device_;
  bool bgra_ = true;
  HostBuffer view_, window_;
  int viewWidth_ = 0, viewHeight_ = 0, windowWidth_ = 0, windowHeight_ = 0;
};

}  // namespace thinvol::app
