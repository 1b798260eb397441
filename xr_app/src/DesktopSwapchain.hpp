// The desktop window's Vulkan swapchain: surface format choice, the images
// and their views and framebuffers (recreated on resize), the render pass the
// panel is drawn in (created once: the format never changes), and the frame
// synchronisation (one frame in flight: the window is not the bottleneck,
// the volume render is). A frame is two submissions on the one queue: the
// renderer's (Renderer::renderFrame into the acquired image, waiting on the
// acquire semaphore) and ours (the panel pass, signalling the present's).
#pragma once

#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/Device.hpp"

namespace thinvol::app {

class DesktopSwapchain {
 public:
  // surface: created by the window on the renderer's instance; the device's
  // queue family was chosen able to present to it (DeviceOptions filter).
  DesktopSwapchain(const gpu::Device& device, VkSurfaceKHR surface);
  ~DesktopSwapchain();
  DesktopSwapchain(const DesktopSwapchain&) = delete;
  DesktopSwapchain& operator=(const DesktopSwapchain&) = delete;

  // (Re)creates the swapchain for a framebuffer of width x height (> 0).
  void recreate(std::uint32_t width, std::uint32_t height);

  struct Frame {
    std::uint32_t imageIndex = 0;
    VkImage image = VK_NULL_HANDLE;
    VkFramebuffer framebuffer = VK_NULL_HANDLE;
    VkCommandBuffer cmd = VK_NULL_HANDLE;  // begun, one-time submit
    // Set by whoever submitted work waiting on acquired() (the renderer);
    // otherwise end() waits on it.
    bool acquireWaited = false;
  };
  // Waits for the previous frame, acquires an image and begins the command
  // buffer. False: the swapchain is out of date (recreate, then try again).
  bool begin(Frame& frame);
  // Ends and submits the command buffer and presents. False: out of date or
  // suboptimal (recreate before the next frame).
  bool end(const Frame& frame);
  // Signalled by the acquire of begin(); wait on it at COLOR_ATTACHMENT_OUTPUT.
  VkSemaphore acquired() const { return acquired_; }
  // Blocks until the last submitted frame finished on the GPU.
  void waitIdle();

  VkFormat format() const { return format_; }
  bool srgb() const {
    return format_ == VK_FORMAT_B8G8R8A8_SRGB || format_ == VK_FORMAT_R8G8B8A8_SRGB;
  }
  VkRenderPass renderPass() const { return renderPass_; }
  VkExtent2D extent() const { return extent_; }
  std::uint32_t imageCount() const { return std::uint32_t(images_.size()); }
  std::uint32_t minImageCount() const { return minImageCount_; }

 private:
  void destroyImages();

  const gpu::Device& device_;
  VkSurfaceKHR surface_;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkColorSpaceKHR colorSpace_ = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkExtent2D extent_{0, 0};
  std::uint32_t minImageCount_ = 2;
  VkRenderPass renderPass_ = VK_NULL_HANDLE;
  std::vector<VkImage> images_;
  std::vector<VkImageView> views_;
  std::vector<VkFramebuffer> framebuffers_;
  std::vector<VkSemaphore> renderDone_;  // per image: present waits on it
  VkSemaphore acquired_ = VK_NULL_HANDLE;
  VkFence inFlight_ = VK_NULL_HANDLE;
  bool submitted_ = false;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
};

}  // namespace thinvol::app
