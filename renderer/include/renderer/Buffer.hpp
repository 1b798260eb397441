// A VkBuffer with its sub-allocation; host-visible ones stay mapped.
#pragma once

#include <cstddef>
#include <string>

#include "renderer/DeviceHandle.hpp"
#include "renderer/MemoryAllocator.hpp"

namespace thinvol::gpu {

class Buffer {
 public:
  Buffer() = default;
  static Result<Buffer> create(const Device& device, MemoryAllocator& allocator, VkDeviceSize size,
                               VkBufferUsageFlags usage, MemoryUsage memory,
                               const std::string& name);
  ~Buffer() { release(); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  Buffer(Buffer&& o) noexcept { *this = std::move(o); }
  Buffer& operator=(Buffer&& o) noexcept;

  VkBuffer handle() const { return buffer_.get(); }
  VkDeviceSize size() const { return size_; }
  std::byte* mapped() const { return allocation_.mapped; }  // null unless host-visible
  explicit operator bool() const { return bool(buffer_); }

  // Writes bytes [offset, offset + size) through a temporary staging buffer
  // (device-local buffers) or directly (mapped ones), then makes them visible
  // to every later read.
  Result<void> write(const Device& device, MemoryAllocator& allocator, VkDeviceSize offset,
                     const void* data, VkDeviceSize size) const;

 private:
  void release();
  DeviceHandle<VkBuffer> buffer_;
  Allocation allocation_;
  MemoryAllocator* allocator_ = nullptr;
  VkDeviceSize size_ = 0;
};

}  // namespace thinvol::gpu
