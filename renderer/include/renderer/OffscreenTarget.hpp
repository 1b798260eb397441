// A headless render target: one colour image (RGBA32F, premultiplied), its
// framebuffer for a given render pass, and a host buffer it is copied into.
#pragma once

#include "renderer/Buffer.hpp"
#include "renderer/GpuImage.hpp"
#include "scene/Image.hpp"

namespace thinvol::gpu {

class OffscreenTarget {
 public:
  static constexpr VkFormat kFormat = VK_FORMAT_R32G32B32A32_SFLOAT;

  OffscreenTarget() = default;
  static Result<OffscreenTarget> create(const Device& device, MemoryAllocator& allocator, int width,
                                        int height, VkRenderPass renderPass);
  OffscreenTarget(OffscreenTarget&&) noexcept = default;
  OffscreenTarget& operator=(OffscreenTarget&&) noexcept = default;
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  VkFramebuffer framebuffer() const { return framebuffer_.get(); }
  // For passes that build their own framebuffer around the colour image.
  VkImageView colorView() const { return color_.view(); }
  // Records the copy of the colour image (in TRANSFER_SRC_OPTIMAL, as the
  // render pass leaves it) into the host buffer.
  void recordReadback(VkCommandBuffer cmd) const;
  // After the submission that recorded the readback finished.
  ImageRGBA read() const;

 private:
  GpuImage color_;
  DeviceHandle<VkFramebuffer> framebuffer_;
  Buffer readback_;
  int width_ = 0, height_ = 0;
};

}  // namespace thinvol::gpu
