#include "renderer/MemoryAllocator.hpp"

#include <algorithm>
#include <string>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

MemoryAllocator::MemoryAllocator(const Device& device, VkDeviceSize blockSize)
    : device_(device), blockSize_(blockSize) {}

MemoryAllocator::~MemoryAllocator() {
  for (Block& b : blocks_)
    if (b.memory != VK_NULL_HANDLE) vkFreeMemory(device_.handle(), b.memory, nullptr);
}

int MemoryAllocator::memoryType(std::uint32_t typeBits, MemoryUsage usage) const {
  const auto& mp = device_.memoryProperties();
  VkMemoryPropertyFlags required = 0, preferred = 0;
  switch (usage) {
    case MemoryUsage::DeviceLocal:
      preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
      break;
    case MemoryUsage::Upload:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
    case MemoryUsage::Readback:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
      break;
  }
  int fallback = -1;
  for (std::uint32_t i = 0; i < mp.memoryTypeCount; ++i) {
    if (!(typeBits & (1u << i))) continue;
    VkMemoryPropertyFlags f = mp.memoryTypes[i].propertyFlags;
    if ((f & required) != required) continue;
    if ((f & preferred) == preferred) return int(i);
    if (fallback < 0) fallback = int(i);
  }
  return fallback;
}

bool MemoryAllocator::newBlock(std::uint32_t type, VkDeviceSize size, bool linear, bool dedicated,
                               std::uint32_t& index) {
  VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  info.allocationSize = size;
  info.memoryTypeIndex = type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkResult r = vkAllocateMemory(device_.handle(), &info, nullptr, &memory);
  if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY) return false;
  CHECK_VK(r);
  Block b;
  b.memory = memory;
  b.size = size;
  b.type = type;
  b.linear = linear;
  b.dedicated = dedicated;
  b.freeRanges.push_back({0, size});
  const auto flags = device_.memoryProperties().memoryTypes[type].propertyFlags;
  if (flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) {
    void* p = nullptr;
    CHECK_VK(vkMapMemory(device_.handle(), memory, 0, VK_WHOLE_SIZE, 0, &p));
    b.mapped = static_cast<std::byte*>(p);
  }
  // Reuse an empty slot left by a freed dedicated block.
  auto slot = std::find_if(blocks_.begin(), blocks_.end(),
                           [](const Block& x) { return x.memory == VK_NULL_HANDLE; });
  if (slot != blocks_.end()) {
    *slot = std::move(b);
    index = std::uint32_t(slot - blocks_.begin());
  } else {
    blocks_.push_back(std::move(b));
    index = std::uint32_t(blocks_.size() - 1);
  }
  device_.setName(memory, VK_OBJECT_TYPE_DEVICE_MEMORY,
                  "thinvol memory block " + std::to_string(index) + " (type " +
                      std::to_string(type) + (dedicated ? ", dedicated)" : ")"));
  return true;
}

bool MemoryAllocator::carve(Block& b, VkDeviceSize size, VkDeviceSize alignment,
                            VkDeviceSize& offset) {
  for (std::size_t i = 0; i < b.freeRanges.size(); ++i) {
    Range r = b.freeRanges[i];
    VkDeviceSize start = (r.offset + alignment - 1) / alignment * alignment;
    if (start + size > r.offset + r.size) continue;
    // Split into [r.offset, start) and [start + size, end).
    std::vector<Range> pieces;
    if (start > r.offset) pieces.push_back({r.offset, start - r.offset});
    if (start + size < r.offset + r.size)
      pieces.push_back({start + size, r.offset + r.size - start - size});
    b.freeRanges.erase(b.freeRanges.begin() + std::ptrdiff_t(i));
    b.freeRanges.insert(b.freeRanges.begin() + std::ptrdiff_t(i), pieces.begin(), pieces.end());
    b.used += size;
    offset = start;
    return true;
  }
  return false;
}

Result<Allocation> MemoryAllocator::allocate(const VkMemoryRequirements& req, MemoryUsage usage,
                                             bool linear, const char* name) {
  int type = memoryType(req.memoryTypeBits, usage);
  CHECK_MSG(type >= 0, std::string("no memory type for ") + name);
  VkDeviceSize alignment = std::max<VkDeviceSize>(1, req.alignment);
  std::uint32_t index = UINT32_MAX;
  VkDeviceSize offset = 0;
  if (req.size > blockSize_ / 2) {
    if (!newBlock(std::uint32_t(type), req.size, linear, true, index))
      return Error{ErrorCode::Unsupported, name, "out of GPU memory"};
    CHECK(carve(blocks_[index], req.size, alignment, offset));
  } else {
    for (std::uint32_t i = 0; i < blocks_.size() && index == UINT32_MAX; ++i) {
      Block& b = blocks_[i];
      if (b.memory == VK_NULL_HANDLE || b.dedicated || b.type != std::uint32_t(type) ||
          b.linear != linear)
        continue;
      if (carve(b, req.size, alignment, offset)) index = i;
    }
    if (index == UINT32_MAX) {
      if (!newBlock(std::uint32_t(type), blockSize_, linear, false, index))
        return Error{ErrorCode::Unsupported, name, "out of GPU memory"};
      CHECK(carve(blocks_[index], req.size, alignment, offset));
    }
  }
  const Block& b = blocks_[index];
  Allocation a;
  a.memory = b.memory;
  a.offset = offset;
  a.size = req.size;
  a.mapped = b.mapped ? b.mapped + offset : nullptr;
  a.block = index;
  return a;
}

void MemoryAllocator::free(const Allocation& a) {
  if (!a) return;
  CHECK(a.block < blocks_.size() && blocks_[a.block].memory == a.memory);
  Block& b = blocks_[a.block];
  b.used -= a.size;
  if (b.dedicated) {
    vkFreeMemory(device_.handle(), b.memory, nullptr);
    b = Block{};
    return;
  }
  auto it = std::lower_bound(b.freeRanges.begin(), b.freeRanges.end(), a.offset,
                             [](const Range& r, VkDeviceSize off) { return r.offset < off; });
  it = b.freeRanges.insert(it, Range{a.offset, a.size});
  // Coalesce with the next, then the previous neighbour.
  auto next = it + 1;
  if (next != b.freeRanges.end() && it->offset + it->size == next->offset) {
    it->size += next->size;
    b.freeRanges.erase(next);
  }
  if (it != b.freeRanges.begin()) {
    auto prev = it - 1;
    if (prev->offset + prev->size == it->offset) {
      prev->size += it->size;
      b.freeRanges.erase(it);
    }
  }
}

MemoryAllocator::Stats MemoryAllocator::stats() const {
  Stats s;
  for (const Block& b : blocks_) {
    if (b.memory == VK_NULL_HANDLE) continue;
    ++s.blocks;
    s.reserved += b.size;
    s.used += b.used;
  }
  return s;
}

}  // namespace thinvol::gpu
