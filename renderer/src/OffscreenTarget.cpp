#include "renderer/OffscreenTarget.hpp"

#include <cstring>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

Result<OffscreenTarget> OffscreenTarget::create(const Device& device, MemoryAllocator& allocator,
                                                int width, int height, VkRenderPass renderPass) {
  CHECK(width > 0 && height > 0);
  const auto& limits = device.properties().limits;
  if (std::uint32_t(width) > limits.maxFramebufferWidth ||
      std::uint32_t(height) > limits.maxFramebufferHeight)
    return Error{ErrorCode::Unsupported, "gpu",
                 "image larger than the device's framebuffer limit (" +
                     std::to_string(limits.maxFramebufferWidth) + " x " +
                     std::to_string(limits.maxFramebufferHeight) + ")"};
  OffscreenTarget t;
  t.width_ = width;
  t.height_ = height;
  VkImageCreateInfo info =
      imageInfo(VK_IMAGE_TYPE_2D, kFormat, {std::uint32_t(width), std::uint32_t(height), 1},
                VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  auto color = GpuImage::create(device, allocator, info, VK_IMAGE_VIEW_TYPE_2D, "offscreen colour");
  if (!color) return color.error();
  t.color_ = std::move(*color);

  VkImageView view = t.color_.view();
  VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fb.renderPass = renderPass;
  fb.attachmentCount = 1;
  fb.pAttachments = &view;
  fb.width = std::uint32_t(width);
  fb.height = std::uint32_t(height);
  fb.layers = 1;
  VkFramebuffer raw = VK_NULL_HANDLE;
  CHECK_VK(vkCreateFramebuffer(device.handle(), &fb, nullptr, &raw));
  t.framebuffer_ = DeviceHandle<VkFramebuffer>(device.handle(), raw, vkDestroyFramebuffer);
  device.setName(raw, VK_OBJECT_TYPE_FRAMEBUFFER, "offscreen framebuffer");

  auto rb =
      Buffer::create(device, allocator, VkDeviceSize(width) * height * sizeof(glm::vec4),
                     VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::Readback, "offscreen readback");
  if (!rb) return rb.error();
  t.readback_ = std::move(*rb);
  return t;
}

void OffscreenTarget::recordReadback(VkCommandBuffer cmd) const {
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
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

ImageRGBA OffscreenTarget::read() const {
  ImageRGBA image(width_, height_);
  // Row 0 of the framebuffer is the top row, as in ImageRGBA.
  std::memcpy(image.pixels.data(), readback_.mapped(), image.pixels.size() * sizeof(glm::vec4));
  return image;
}

}  // namespace thinvol::gpu
