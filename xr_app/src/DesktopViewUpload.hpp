// The 3-D view into the swapchain image, the interim way: the renderer's
// ImageRGBA (premultiplied, i.e. composited over black) is converted once per
// render into a persistently mapped staging buffer, and every frame copies it
// into the acquired image (a GPU copy, no re-render when nothing changed).
// This is the one file to replace when the renderer renders straight into
// the swapchain image (the "external image" target).
//
// Bytes: round(255 v) per channel, alpha 255 — exactly what `thinvol render
// --opaque` writes to its PNG. A transfer copy never converts, so a UNORM
// and an sRGB swapchain show the same bytes (the PNG's, which viewers treat
// as sRGB); only the panel, drawn by a shader, gets the sRGB encode on an
// sRGB swapchain. B8G8R8A8 and R8G8B8A8 differ only in the byte order here.
#pragma once

#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/Device.hpp"
#include "scene/Image.hpp"

namespace thinvol::app {

class DesktopViewUpload {
 public:
  DesktopViewUpload(const gpu::Device& device, VkFormat swapchainFormat);
  ~DesktopViewUpload();
  DesktopViewUpload(const DesktopViewUpload&) = delete;
  DesktopViewUpload& operator=(const DesktopViewUpload&) = delete;

  // Converts a new render into the staging buffer. Call only while no frame
  // that reads it is in flight (after DesktopSwapchain::waitIdle).
  void setImage(const ImageRGBA& image);
  bool hasImage() const { return width_ > 0; }

  // Records: the whole image cleared to black, the view copied to its top-left
  // corner; leaves the image in TRANSFER_DST_OPTIMAL (the panel pass's
  // initial layout). With readBack, also copies the view region into a
  // readback buffer, fetched by readBackImage() once the frame finished.
  void record(VkCommandBuffer cmd, VkImage image, VkExtent2D extent, bool readBack);
  // The view region as the swapchain image held it (premultiplied, alpha 1).
  ImageRGBA readBackImage() const { return toImage(readback_, readbackWidth_, readbackHeight_); }
  // Records, after the panel pass (image in PRESENT_SRC_KHR, left so), a copy
  // of the whole window (view, panel and outlines) for readBackWindow().
  void recordWindowReadBack(VkCommandBuffer cmd, VkImage image, VkExtent2D extent);
  ImageRGBA readBackWindow() const { return toImage(window_, windowWidth_, windowHeight_); }

 private:
  struct HostBuffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    std::uint8_t* mapped = nullptr;
    VkDeviceSize size = 0;
  };
  void ensure(HostBuffer& b, VkDeviceSize size, VkBufferUsageFlags usage, const char* name);
  void release(HostBuffer& b);
  ImageRGBA toImage(const HostBuffer& b, int width, int height) const;

  const gpu::Device& device_;
  bool bgra_ = true;
  int width_ = 0, height_ = 0;
  HostBuffer staging_, readback_, window_;
  int readbackWidth_ = 0, readbackHeight_ = 0, windowWidth_ = 0, windowHeight_ = 0;
};

}  // namespace thinvol::app
