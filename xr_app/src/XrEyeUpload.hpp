// Images into and out of swapchain images the app does not render into:
// the quad layers' pictures (premultiplied, alpha kept, converted to 8 bits
// in a host-visible staging buffer and copied with vkCmdCopyBufferToImage),
// and the --capture read-back of the eyes (which the renderer writes
// straight into their swapchain images, Renderer::renderFrame).
//
// Colour encoding: the renderer's values are display values, the ones a PNG
// of `thinvol render` stores. An *_SRGB swapchain stores exactly those bytes
// (the runtime decodes them to linear and the display re-encodes them); a
// UNORM swapchain is read as linear by the runtime, so a quad picture is
// decoded from sRGB first. XrSwapchains prefers the _SRGB formats.
#pragma once

#include <cstdint>

#include <vulkan/vulkan.h>

#include "renderer/Device.hpp"
#include "scene/Image.hpp"

namespace thinvol::app {

// The 8-bit formats the uploader writes (R8G8B8A8 / B8G8R8A8, UNORM or SRGB).
bool eyeFormatSupported(VkFormat format);

// One image memory barrier on the colour aspect of layer 0, mip 0 (the eye,
// quad-layer and mirror images).
void recordColorBarrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                        VkAccessFlags srcAccess, VkAccessFlags dstAccess,
                        VkPipelineStageFlags srcStage, VkPipelineStageFlags dstStage);
bool eyeFormatIsSrgb(VkFormat format);

class XrEyeUpload {
 public:
  explicit XrEyeUpload(const gpu::Device& device) : device_(device) {}
  ~XrEyeUpload();
  XrEyeUpload(const XrEyeUpload&) = delete;
  XrEyeUpload& operator=(const XrEyeUpload&) = delete;

  // image: a swapchain image in VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL (as
  // OpenXR hands it over and wants it back) of the picture's size and a
  // supported format. Alpha is stored and rgb stays premultiplied, as
  // OpenXR's layer blending expects by default.
  void upload(const ImageRGBA& picture, VkImage image, VkFormat format);
  // The bytes of a swapchain image (in COLOR_ATTACHMENT_OPTIMAL, left so)
  // as values in [0, 1] (alpha 1): what the renderer's external pass wrote
  // (display values for UNORM and _SRGB formats alike).
  ImageRGBA readBack(VkImage image, VkFormat format, int width, int height);

 private:
  struct HostBuffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    void* mapped = nullptr;
    VkDeviceSize size = 0;
  };
  void ensure(HostBuffer& b, VkDeviceSize size, VkBufferUsageFlags usage, const char* name);
  void release(HostBuffer& b);

  const gpu::Device& device_;
  HostBuffer staging_, readback_;
};

}  // namespace thinvol::app
