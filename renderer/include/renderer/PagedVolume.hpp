// A volume far larger than GPU memory, with only some bricks resident: a
// fixed pool of brick slots (one 3-D texture of slots of B + 2 voxels a
// side: a brick of B³ and a one-voxel apron, clamped to the level's edge as
// Volume::sampleIndex clamps), a page table per level of a multiresolution
// source mapping each brick to a slot, a constant (a uniform brick: nothing
// stored) or "absent", and every mapped brick's min/max (empty-space
// skipping). The shader (shaders/paged_sampling.glsl) draws an absent brick
// from the finest coarser level resident there; the coarsest level's
// bricks are pinned (never evicted) and not held to the upload budget, so
// once it is uploaded there is always something to draw.
//
//   PagedVolume pv = *PagedVolume::create(device, allocator, desc, poolBytes);
//   pv.upload(device, allocator, bricks, budget);   // LRU eviction when full
#pragma once

#include <cstdint>
#include <list>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/Buffer.hpp"
#include "renderer/GpuImage.hpp"
#include "renderer/VolumeBinding.hpp"
#include "scene/BrickBuilder.hpp"
#include "scene/Preintegration.hpp"
#include "scene/RenderParams.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol::gpu {

class Device;
struct MarchUniforms;

struct PagedVolumeDesc {
  std::vector<SourceLevel> levels;  // level 0 the finest; at most PagedVolume::kMaxLevels
  VoxelType type = VoxelType::U8;
  int brickSize = 32;                     // B
  VkDeviceSize poolBytes = 0;             // 0: RendererOptions::gpuMemory
  VkDeviceSize uploadBytesPerFrame = 0;   // 0: RendererOptions::uploadBytesPerFrame
};

struct BrickId {
  int level = 0;
  glm::ivec3 brick{0};
  bool operator==(const BrickId&) const = default;
};

// One brick's content (scene's BrickBuilder makes these from a source).
struct BrickUpload {
  BrickId id;
  bool uniform = false;  // every voxel of the slot's (B + 2)³ equals value
  double value = 0.0;
  double minValue = 0.0, maxValue = 0.0;  // over the (B + 2)³ voxels
  // (B + 2)³ voxels of the volume's type, x fastest: the level's voxels
  // [b B - 1, b B + B] per axis, clamped to its edge; empty when uniform.
  std::span<const std::byte> voxels;
};

// A BrickBuilder brick as an upload (its voxels borrowed: keep it alive).
inline BrickUpload uploadOf(const BuiltBrick& b) {
  return {{b.level, b.brick}, b.uniform, b.value, b.minValue, b.maxValue, b.voxels};
}

struct BrickUploadResult {
  std::size_t accepted = 0;  // the first `accepted` bricks were taken; the rest wait
  std::uint64_t bytes = 0;   // voxel bytes copied into the pool
  std::size_t evicted = 0;   // bricks evicted to make room
};

struct PagedVolumeStats {
  std::uint64_t residentBricks = 0;  // mapped bricks, every level (slots + uniform)
  std::uint64_t slotsUsed = 0, slotCount = 0;
  std::uint64_t bytesUploaded = 0, evictions = 0;  // since creation
};

class PagedVolume {
 public:
  static constexpr int kMaxLevels = 8;  // shaders/paged_sampling.glsl's kMaxPagedLevels
  static constexpr std::uint32_t kAbsent = 0xFFFFFFFFu, kConstant = 0xFFFFFFFEu;

  // BadInput for levels the shader cannot take (none, more than kMaxLevels,
  // empty dims, brickSize < 2); Unsupported when not one slot fits poolBytes.
  static Result<PagedVolume> create(const Device& device, MemoryAllocator& allocator,
                                    const PagedVolumeDesc& desc, VkDeviceSize poolBytes);
  PagedVolume(PagedVolume&&) noexcept = default;
  PagedVolume& operator=(PagedVolume&&) noexcept = default;

  // Takes the bricks in order while the budget lasts (voxel bytes; the
  // coarsest level's bricks and uniform bricks are free) and while a slot
  // is free or can be evicted (least recently uploaded or touched, not
  // pinned, not taken by this call). A brick already resident is replaced.
  // BadInput for a brick outside its level or voxels of the wrong size.
  Result<BrickUploadResult> upload(const Device& device, MemoryAllocator& allocator,
                                   std::span<const BrickUpload> bricks, VkDeviceSize budget);
  // Marks resident bricks as used now (eviction takes the others first).
  void touch(std::span<const BrickId> ids);
  bool resident(const BrickId& id) const;

  PagedVolumeStats stats() const;
  const PagedVolumeDesc& desc() const { return desc_; }
  int slotSize() const { return desc_.brickSize + 2; }
  glm::ivec3 grid(int level) const { return grids_[std::size_t(level)]; }
  float valueScale() const { return valueScale_; }
  VolumeBinding binding() const;

  // As VolumeTexture::prepare (skipping over level 0's bricks of B).
  void prepare(const RenderParams& p, double minSpacing, MarchUniforms& u);
  // The shader's per-frame counters (fallback pixels, skipping pixels):
  // zeroed before a frame, read after it.
  void resetFeedback();
  glm::u64vec2 feedback() const;

 private:
  PagedVolume() = default;
  PagedVolumeDesc desc_;
  std::vector<glm::ivec3> grids_;
  std::vector<std::uint64_t> firstEntry_;
  GpuImage pool_;
  DeviceHandle<VkSampler> sampler_;
  glm::ivec3 poolSlots_{0};
  Buffer pageTable_, ranges_, feedback_, table_;
  PreintegrationTable tableCpu_;
  float valueScale_ = 1.0f;
  bool hardwareFilter_ = true;

  // Host mirrors: entries and ranges per brick of every level; per slot
  // the entry it holds, whether pinned, and its place in the LRU list.
  std::vector<std::uint32_t> entries_;
  std::vector<glm::vec2> rangesCpu_;
  static constexpr std::uint64_t kFree = ~std::uint64_t(0);
  std::vector<std::uint64_t> slotEntry_;
  std::vector<bool> slotPinned_;
  std::vector<std::uint64_t> slotStamp_;  // the upload call that last wrote it
  std::list<std::uint32_t> lru_;          // unpinned slots in use, front = most recent
  // (Flags, not end(): a moved list's end() is another node.)
  std::vector<std::list<std::uint32_t>::iterator> lruPos_;
  std::vector<bool> inLru_;
  std::vector<std::uint32_t> freeSlots_;
  std::uint64_t stamp_ = 0;
  PagedVolumeStats stats_;

  // Mapped entries per level, and the flag the shader sees (grid.w).
  std::vector<std::uint64_t> levelResident_;
  std::vector<std::int32_t> levelFlag_;

  std::uint64_t entryIndex(const BrickId& id) const;
  std::size_t levelOfEntry(std::uint64_t entry) const;
  Result<void> writeLevelFlags(const Device& device, MemoryAllocator& allocator);
  void releaseSlot(std::uint32_t slot);
};

}  // namespace thinvol::gpu
