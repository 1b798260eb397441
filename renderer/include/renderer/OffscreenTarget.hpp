// The renderer's own colour image: RGBA32F, premultiplied, one layer per
// view of a frame (two for a stereo pair: the layers a multiview pass
// writes), a 2D view of each layer, an array view of all of them, and a
// host buffer they are copied into for a PNG (readback).
#pragma once

#include <array>
#include <cstdint>

#include "renderer/Buffer.hpp"
#include "renderer/GpuImage.hpp"
#include "scene/Image.hpp"

namespace thinvol::gpu {

class OffscreenTarget {
 public:
  static constexpr VkFormat kFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
  static constexpr int kMaxLayers = 2;

  OffscreenTarget() = default;
  // readback false: no host buffer (an intermediate layer that is only
  // sampled; recordReadback and read must not be called).
  static Result<OffscreenTarget> create(const Device& device, MemoryAllocator& allocator, int width,
                                        int height, int layers = 1, bool readback = true);
  OffscreenTarget(OffscreenTarget&&) noexcept = default;
  OffscreenTarget& operator=(OffscreenTarget&&) noexcept = default;
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  int layers() const { return layers_; }
  // Unique per created target (handles may be reused after destruction):
  // what the passes key their framebuffers on.
  std::uint64_t serial() const { return serial_; }
  VkImage image() const { return color_.handle(); }
  // All layers (the attachment of a multiview pass).
  VkImageView arrayView() const { return color_.view(); }
  // One layer (the attachment of a single-view pass).
  VkImageView layerView(int layer) const { return layerViews_[std::size_t(layer)].get(); }
  // Records the copy of every layer (in TRANSFER_SRC_OPTIMAL, as the passes
  // leave it) into the host buffer.
  void recordReadback(VkCommandBuffer cmd) const;
  // A layer, after the submission that recorded the readback finished.
  ImageRGBA read(int layer = 0) const;

 private:
  GpuImage color_;
  std::array<DeviceHandle<VkImageView>, kMaxLayers> layerViews_;
  Buffer readback_;
  int width_ = 0, height_ = 0, layers_ = 0;
  std::uint64_t serial_ = 0;
};

}  // namespace thinvol::gpu
