#include "renderer/Buffer.hpp"

#include <cstring>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

Result<Buffer> Buffer::create(const Device& device, MemoryAllocator& allocator, VkDeviceSize size,
                              VkBufferUsageFlags usage, MemoryUsage memory,
                              const std::string& name) {
  CHECK(size > 0);
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = size;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer raw = VK_NULL_HANDLE;
  CHECK_VK(vkCreateBuffer(device.handle(), &info, nullptr, &raw));
  Buffer b;
  b.buffer_ = DeviceHandle<VkBuffer>(device.handle(), raw, vkDestroyBuffer);
  b.size_ = size;
  device.setName(raw, VK_OBJECT_TYPE_BUFFER, name);
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device.handle(), raw, &req);
  auto a = allocator.allocate(req, memory, true, name.c_str());
  if (!a) return a.error();
  b.allocation_ = *a;
  b.allocator_ = &allocator;
  CHECK_VK(vkBindBufferMemory(device.handle(), raw, a->memory, a->offset));
  return b;
}

Result<void> Buffer::write(const Device& device, MemoryAllocator& allocator, VkDeviceSize offset,
                           const void* data, VkDeviceSize size) const {
  CHECK(offset + size <= size_);
  if (size == 0) return {};
  if (mapped()) {
    std::memcpy(mapped() + offset, data, size);
    return {};
  }
  auto staging = Buffer::create(device, allocator, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                MemoryUsage::Upload, "staging");
  if (!staging) return staging.error();
  std::memcpy(staging->mapped(), data, size);
  device.submitOnce("buffer upload", [&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, offset, size};
    vkCmdCopyBuffer(cmd, staging->handle(), handle(), 1, &region);
    VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0,
                         1, &b, 0, nullptr, 0, nullptr);
  });
  return {};
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    release();
    buffer_ = std::move(o.buffer_);
    allocation_ = std::exchange(o.allocation_, Allocation{});
    allocator_ = std::exchange(o.allocator_, nullptr);
    size_ = std::exchange(o.size_, 0);
  }
  return *this;
}

void Buffer::release() {
  buffer_.reset();  // the buffer goes before its memory
  if (allocator_) allocator_->free(allocation_);
  allocation_ = Allocation{};
  allocator_ = nullptr;
}

}  // namespace thinvol::gpu
