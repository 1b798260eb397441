// A small device-memory allocator: a few large blocks per memory type,
// sub-allocated by offset with a first-fit free list (coalesced on free).
// Buffers and optimally tiled images live in separate blocks, so that
// bufferImageGranularity never matters. Requests larger than half a block get
// a dedicated block of their own, released with them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/Device.hpp"
#include "scene/Result.hpp"

namespace thinvol::gpu {

enum class MemoryUsage {
  DeviceLocal,  // sampled / attachment / vertex data, written by transfers
  Upload,       // host-visible, coherent, persistently mapped: staging, uniforms
  Readback,     // host-visible, coherent, preferably cached: image readback
};

struct Allocation {
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize offset = 0, size = 0;
  std::byte* mapped = nullptr;  // host-visible memory only
  std::uint32_t block = UINT32_MAX;
  explicit operator bool() const { return memory != VK_NULL_HANDLE; }
};

class MemoryAllocator {
 public:
  explicit MemoryAllocator(const Device& device, VkDeviceSize blockSize = VkDeviceSize(64) << 20);
  ~MemoryAllocator();
  MemoryAllocator(const MemoryAllocator&) = delete;
  MemoryAllocator& operator=(const MemoryAllocator&) = delete;

  // Unsupported "out of GPU memory" when no block can be had.
  Result<Allocation> allocate(const VkMemoryRequirements& req, MemoryUsage usage, bool linear,
                              const char* name);
  void free(const Allocation& a);

  struct Stats {
    std::size_t blocks = 0;
    VkDeviceSize reserved = 0, used = 0;
  };
  Stats stats() const;

 private:
  struct Range {
    VkDeviceSize offset, size;
  };
  struct Block {
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    std::uint32_t type = 0;
    bool linear = true, dedicated = false;
    std::byte* mapped = nullptr;
    std::vector<Range> freeRanges;  // sorted by offset
    VkDeviceSize used = 0;
  };

  const Device& device_;
  VkDeviceSize blockSize_;
  std::vector<Block> blocks_;  // a freed dedicated block leaves an empty slot

  int memoryType(std::uint32_t typeBits, MemoryUsage usage) const;
  bool newBlock(std::uint32_t type, VkDeviceSize size, bool linear, bool dedicated,
                std::uint32_t& index);
  static bool carve(Block& b, VkDeviceSize size, VkDeviceSize alignment, VkDeviceSize& offset);
};

}  // namespace thinvol::gpu
