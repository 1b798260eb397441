#include "DesktopReadback.hpp"

#include "renderer/VulkanCheck.hpp"

namespace thinvol::app {

DesktopReadback::DesktopReadback(const gpu::Device& device, VkFormat swapchainFormat)
    : device_(device),
      bgra_(swapchainFormat == VK_FORMAT_B8G8R8A8_UNORM ||
            swapchainFormat == VK_FORMAT_B8G8R8A8_SRGB) {}

DesktopReadback::~DesktopReadback() {
  release(view_);
  release(window_);
}

void DesktopReadback::release(HostBuffer& b) {
  VkDevice d = device_.handle();
  if (b.buffer) vkDestroyBuffer(d, b.buffer, nullptr);
  if (b.memory) vkFreeMemory(d, b.memory, nullptr);
  b = HostBuffer{};
}

void DesktopReadback::ensure(HostBuffer& b, VkDeviceSize size, const char* name) {
  if (b.size >= size) return;
  release(b);
  VkDevice d = device_.handle();
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = size;
  bi.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  CHECK_VK(vkCreateBuffer(d, &bi, nullptr, &b.buffer));
  device_.setName(b.buffer, VK_OBJECT_TYPE_BUFFER, name);
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(d, b.buffer, &req);
  const auto& mp = device_.memoryProperties();
  const VkMemoryPropertyFlags want =
      VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  std::uint32_t type = UINT32_MAX;
  for (std::uint32_t i = 0; i < mp.memoryTypeCount && type == UINT32_MAX; ++i)
    if ((req.memoryTypeBits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want)
      type = i;
  CHECK(type != UINT32_MAX);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = type;
  CHECK_VK(vkAllocateMemory(d, &ai, nullptr, &b.memory));
  device_.setName(b.memory, VK_OBJECT_TYPE_DEVICE_MEMORY, name);
  CHECK_VK(vkBindBufferMemory(d, b.buffer, b.memory, 0));
  void* p = nullptr;
  CHECK_VK(vkMapMemory(d, b.memory, 0, VK_WHOLE_SIZE, 0, &p));
  b.mapped = static_cast<std::uint8_t*>(p);
  b.size = size;
}

void DesktopReadback::record(VkCommandBuffer cmd, VkImage image, VkImageLayout layout,
                             VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                             VkExtent2D extent, HostBuffer& b) {
  VkImageMemoryBarrier ib{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  ib.srcAccessMask = srcAccess;
  ib.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  ib.oldLayout = layout;
  ib.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  ib.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  ib.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  ib.image = image;
  ib.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, srcStage, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, 1,
                       &ib);
  VkBufferImageCopy copy{};
  copy.bufferRowLength = extent.width;
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  copy.imageExtent = {extent.width, extent.height, 1};
  vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, b.buffer, 1, &copy);
  // Back to the layout it came in; the next use (the panel pass, or the
  // present) is ordered after the copy.
  ib.srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  ib.dstAccessMask = srcAccess;
  ib.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  ib.newLayout = layout;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, srcStage, 0, 0, nullptr, 0, nullptr, 1,
                       &ib);
  VkBufferMemoryBarrier host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
  host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  host.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  host.buffer = b.buffer;
  host.size = VK_WHOLE_SIZE;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0,
                       nullptr, 1, &host, 0, nullptr);
}

void DesktopReadback::recordView(VkCommandBuffer cmd, VkImage image, VkExtent2D view) {
  viewWidth_ = int(view.width);
  viewHeight_ = int(view.height);
  ensure(view_, VkDeviceSize(viewWidth_) * viewHeight_ * 4, "desktop screenshot readback");
  record(cmd, image, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
         VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, view,
         view_);
}

void DesktopReadback::recordWindow(VkCommandBuffer cmd, VkImage image, VkExtent2D extent) {
  windowWidth_ = int(extent.width);
  windowHeight_ = int(extent.height);
  ensure(window_, VkDeviceSize(windowWidth_) * windowHeight_ * 4,
         "desktop window screenshot readback");
  record(cmd, image, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
         VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, extent, window_);
}

ImageRGBA DesktopReadback::toImage(const HostBuffer& b, int width, int height) const {
  ImageRGBA img(width, height);
  const std::uint8_t* in = b.mapped;
  if (!in) return img;
  for (auto& px : img.pixels) {
    float c0 = in[0] / 255.0f, c1 = in[1] / 255.0f, c2 = in[2] / 255.0f;
    px = bgra_ ? glm::vec4(c2, c1, c0, 1.0f) : glm::vec4(c0, c1, c2, 1.0f);
    in += 4;
  }
  return img;
}

}  // namespace thinvol::app
