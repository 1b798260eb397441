#include "renderer/OffscreenTarget.hpp"

#include <atomic>
#include <cstring>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

Result<OffscreenTarget> OffscreenTarget::create(const Device& device, MemoryAllocator& allocator,
                                                int width, int height, int layers, bool readback) {
  CHECK(width > 0 && height > 0 && layers >= 1 && layers <= kMaxLayers);
  const auto& limits = device.properties().limits;
  if (std::uint32_t(width) > limits.maxFramebufferWidth ||
      std::uint32_t(height) > limits.maxFramebufferHeight)
    return Error{ErrorCode::Unsupported, "gpu",
                 "image larger than the device's framebuffer limit (" +
                     std::to_string(limits.maxFramebufferWidth) + " x " +
                     std::to_string(limits.maxFramebufferHeight) + ")"};
  static std::atomic<std::uint64_t> serials{0};
  OffscreenTarget t;
  t.width_ = width;
  t.height_ = height;
  t.layers_ = layers;
  t.serial_ = ++serials;
  VkImageCreateInfo info =
      imageInfo(VK_IMAGE_TYPE_2D, kFormat, {std::uint32_t(width), std::uint32_t(height), 1},
                VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                    VK_IMAGE_USAGE_SAMPLED_BIT);  // sampled: copied into external images
  info.arrayLayers = std::uint32_t(layers);
  auto color =
      GpuImage::create(device, allocator, info, VK_IMAGE_VIEW_TYPE_2D_ARRAY, "offscreen colour");
  if (!color) return color.error();
  t.color_ = std::move(*color);
  for (int l = 0; l < layers; ++l) {
    VkImageViewCreateInfo v{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    v.image = t.color_.handle();
    v.viewType = VK_IMAGE_VIEW_TYPE_2D;
    v.format = kFormat;
    v.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, std::uint32_t(l), 1};
    VkImageView raw = VK_NULL_HANDLE;
    CHECK_VK(vkCreateImageView(device.handle(), &v, nullptr, &raw));
    t.layerViews_[std::size_t(l)] =
        DeviceHandle<VkImageView>(device.handle(), raw, vkDestroyImageView);
    device.setName(raw, VK_OBJECT_TYPE_IMAGE_VIEW, "offscreen colour layer " + std::to_string(l));
  }

  if (!readback) return t;
  auto rb =
      Buffer::create(device, allocator, VkDeviceSize(width) * height * layers * sizeof(glm::vec4),
                     VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::Readback, "offscreen readback");
  if (!rb) return rb.error();
  t.readback_ = std::move(*rb);
  return t;
}

void OffscreenTarget::recordReadback(VkCommandBuffer cmd) const {
  CHECK(readback_.handle() != VK_NULL_HANDLE);
  // Layer after layer, tightly packed.
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, std::uint32_t(layers_)};
  region.imageExtent = {std::uint32_t(width_), std::uint32_t(height_), 1};
  vkCmdCopyImageToBuffer(cmd, color_.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                         readback_.handle(), 1, &region);
  VkBufferMemoryBarrier b{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.buffer = readback_.handle();
  b.size = VK_WHOLE_SIZE;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0,
                       nullptr, 1, &b, 0, nullptr);
}

ImageRGBA OffscreenTarget::read(int layer) const {
  CHECK(layer >= 0 && layer < layers_);
  ImageRGBA image(width_, height_);
  // Row 0 of the framebuffer is the top row, as in ImageRGBA.
  const std::size_t bytes = image.pixels.size() * sizeof(glm::vec4);
  std::memcpy(image.pixels.data(), readback_.mapped() + std::size_t(layer) * bytes, bytes);
  return image;
}

}  // namespace thinvol::gpu
