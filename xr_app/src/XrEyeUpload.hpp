// Puts a rendered eye into an acquired swapchain image: the crop of the
// renderer's (premultiplied) image, composited over black, converted to
// 8 bits in a host-visible staging buffer and copied with
// vkCmdCopyBufferToImage. Optionally reads the image back (--capture).
//
// Colour encoding: the renderer's values are display values, the ones a PNG
// of `thinvol render` stores. An *_SRGB swapchain stores exactly those bytes
// (the runtime decodes them to linear and the display re-encodes them); a
// UNORM swapchain is read as linear by the runtime, so the values are
// decoded from sRGB first. XrSession prefers the _SRGB formats.
//
// Kept in one file on purpose: once the renderer can target an external
// VkImage (the views branch), the eye is rendered straight into the
// swapchain image and this copy goes away.
#pragma once

#include <cstdint>
#include <optional>

#include <vulkan/vulkan.h>

#include "XrEyeCamera.hpp"
#include "renderer/Device.hpp"
#include "scene/Image.hpp"

namespace thinvol::app {

// The 8-bit formats the uploader writes (R8G8B8A8 / B8G8R8A8, UNORM or SRGB).
bool eyeFormatSupported(VkFormat format);
bool eyeFormatIsSrgb(VkFormat format);

class XrEyeUpload {
 public:
  explicit XrEyeUpload(const gpu::Device& device) : device_(device) {}
  ~XrEyeUpload();
  XrEyeUpload(const XrEyeUpload&) = delete;
  XrEyeUpload& operator=(const XrEyeUpload&) = delete;

  // image: a swapchain image in VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL (as
  // OpenXR hands it over and wants it back), er.width x er.height, of a
  // supported format. rendered: the camera's image of er. With capture, the
  // image's contents as display values (alpha 1) are returned.
  // With keepAlpha (quad layers), alpha is stored too and rgb stays
  // premultiplied, as OpenXR's layer blending expects by default.
  std::optional<ImageRGBA> upload(const ImageRGBA& rendered, const EyeRender& er, VkImage image,
                                  VkFormat format, bool capture, bool keepAlpha = false);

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
