// `thinvol xr --mirror`: a desktop window (DesktopWindow) showing the left
// eye, which never holds up the XR frame loop: its swapchain presents in
// MAILBOX or IMMEDIATE mode when the surface offers one (else FIFO), images
// are acquired with a zero timeout and a frame without a free image is
// skipped. The left eye's swapchain image is blitted into the window's
// image (same sRGB-ness where the surface allows, so the bytes stay the
// display values). --mirror-screenshot reads the last mirrored image back.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "DesktopWindow.hpp"
#include "renderer/Device.hpp"
#include "renderer/Renderer.hpp"
#include "scene/Image.hpp"

namespace thinvol::app {

class XrMirror {
 public:
  // Before the renderer exists: the window (eye-sized) and the options the
  // renderer needs for it (surface extensions, a presenting queue). The
  // options' instance createHook is wrapped (it must be set already).
  static Result<std::unique_ptr<XrMirror>> open(int width, int height,
                                                gpu::RendererOptions& options);
  ~XrMirror();
  XrMirror(const XrMirror&) = delete;
  XrMirror& operator=(const XrMirror&) = delete;

  // After the renderer: the swapchain on its device.
  void start(const gpu::Device& device, bool screenshot);
  // One frame: image (COLOR_ATTACHMENT_OPTIMAL, left so) shown in the
  // window if a window image is free now; events polled.
  void show(VkImage image, VkFormat format, int width, int height);
  int shown() const { return shown_; }
  int skipped() const { return skipped_; }
  // The last mirrored image (display values), empty before the first.
  const ImageRGBA& lastImage() const { return last_; }

 private:
  XrMirror() = default;
  void createSwapchain();
  void destroySwapchain();

  std::unique_ptr<DesktopWindow> window_;
  const gpu::Device* device_ = nullptr;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkExtent2D extent_{0, 0};
  VkPresentModeKHR mode_ = VK_PRESENT_MODE_FIFO_KHR;
  std::vector<VkImage> images_;
  std::vector<VkSemaphore> done_;  // per image
  VkSemaphore acquired_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkBuffer readback_ = VK_NULL_HANDLE;
  VkDeviceMemory readbackMemory_ = VK_NULL_HANDLE;
  void* mapped_ = nullptr;
  bool screenshot_ = false, recreate_ = false;
  int width_ = 0, height_ = 0, shown_ = 0, skipped_ = 0;
  ImageRGBA last_;
};

}  // namespace thinvol::app
