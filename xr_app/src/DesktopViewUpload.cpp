#include "DesktopViewUpload.hpp"

#include <algorithm>
#include <cmath>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::app {

namespace {

std::uint8_t toByte(float v) {
  return std::uint8_t(std::clamp(std::lround(double(v) * 255.0), 0L, 255L));
}

void barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
             VkAccessFlags srcAccess, VkAccessFlags dstAccess) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = srcAccess;
  b.dstAccessMask = dstAccess;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0,
                       nullptr, 0, nullptr, 1, &b);
}

}  // namespace

DesktopViewUpload::DesktopViewUpload(const gpu::Device& device, VkFormat swapchainFormat)
    : device_(device),
      bgra_(swapchainFormat == VK_FORMAT_B8G8R8A8_UNORM ||
            swapchainFormat == VK_FORMAT_B8G8R8A8_SRGB) {}

DesktopViewUpload::~DesktopViewUpload() {
  release(staging_);
  release(readback_);
  release(window_);
}

void DesktopViewUpload::release(HostBuffer& b) {
  VkDevice d = device_.handle();
  if (b.buffer) vkDestroyBuffer(d, b.buffer, nullptr);
  if (b.memory) vkFreeMemory(d, b.memory, nullptr);
  b = HostBuffer{};
}

void DesktopViewUpload::ensure(HostBuffer& b, VkDeviceSize size, VkBufferUsageFlags usage,
                               const char* name) {
  if (b.size >= size) return;
  release(b);
  VkDevice d = device_.handle();
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = size;
  bi.usage = usage;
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

void DesktopViewUpload::setImage(const ImageRGBA& image) {
  width_ = image.width;
  height_ = image.height;
  ensure(staging_, VkDeviceSize(width_) * height_ * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
         "desktop view staging");
  std::uint8_t* out = staging_.mapped;
  // rgb is premultiplied, i.e. already over black: compositing only sets alpha.
  for (const auto& px : image.pixels) {
    std::uint8_t r = toByte(px.r), g = toByte(px.g), b = toByte(px.b);
    *out++ = bgra_ ? b : r;
    *out++ = g;
    *out++ = bgra_ ? r : b;
    *out++ = 255;
  }
}

void DesktopViewUpload::record(VkCommandBuffer cmd, VkImage image, VkExtent2D extent,
                               bool readBack) {
  barrier(cmd, image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
          VK_ACCESS_TRANSFER_WRITE_BIT);
  VkClearColorValue black{};
  black.float32[3] = 1.0f;
  VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdClearColorImage(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &black, 1, &range);
  barrier(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
          VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
  if (!hasImage()) return;
  VkBufferImageCopy copy{};
  copy.bufferRowLength = std::uint32_t(width_);
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  copy.imageExtent = {std::min(std::uint32_t(width_), extent.width),
                      std::min(std::uint32_t(height_), extent.height), 1};
  vkCmdCopyBufferToImage(cmd, staging_.buffer, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                         &copy);
  if (!readBack) return;
  readbackWidth_ = int(copy.imageExtent.width);
  readbackHeight_ = int(copy.imageExtent.height);
  ensure(readback_, VkDeviceSize(readbackWidth_) * readbackHeight_ * 4,
         VK_BUFFER_USAGE_TRANSFER_DST_BIT, "desktop screenshot readback");
  barrier(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
          VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT);
  VkBufferImageCopy back = copy;
  back.bufferRowLength = std::uint32_t(readbackWidth_);
  vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.buffer, 1,
                         &back);
  barrier(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
          VK_ACCESS_TRANSFER_READ_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
  VkBufferMemoryBarrier host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
  host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  host.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  host.buffer = readback_.buffer;
  host.size = VK_WHOLE_SIZE;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0,
                       nullptr, 1, &host, 0, nullptr);
}

void DesktopViewUpload::recordWindowReadBack(VkCommandBuffer cmd, VkImage image,
                                             VkExtent2D extent) {
  windowWidth_ = int(extent.width);
  windowHeight_ = int(extent.height);
  ensure(window_, VkDeviceSize(windowWidth_) * windowHeight_ * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
         "desktop window screenshot readback");
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  b.oldLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
  b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, 1, &b);
  VkBufferImageCopy copy{};
  copy.bufferRowLength = extent.width;
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  copy.imageExtent = {extent.width, extent.height, 1};
  vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, window_.buffer, 1,
                         &copy);
  b.srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  b.dstAccessMask = 0;
  b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  b.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0,
                       0, nullptr, 0, nullptr, 1, &b);
  VkBufferMemoryBarrier host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
  host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  host.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  host.buffer = window_.buffer;
  host.size = VK_WHOLE_SIZE;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0,
                       nullptr, 1, &host, 0, nullptr);
}

ImageRGBA DesktopViewUpload::toImage(const HostBuffer& b, int width, int height) const {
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
