// What the passes bind of a volume, whether resident whole (VolumeTexture)
// or paged (PagedVolume): the sampled images (binding 1), the min/max
// ranges (8), the pre-integration table (9), the page table (10) and the
// page feedback counters (11), and the pipeline variant it needs.
#pragma once

#include <array>

#include <vulkan/vulkan.h>

namespace thinvol::gpu {

struct VolumeBinding {
  static constexpr int kMaxPieces = 8;  // shaders/volume_sampling.glsl's kMaxVolumePieces
  std::array<VkDescriptorImageInfo, kMaxPieces> images{};  // unused slots repeat the first
  VkDescriptorBufferInfo bricks{}, table{}, pageTable{}, feedback{};
  bool hardwareFilter = true;  // the format filters linearly
  bool pieces = false;         // several texture pieces (VolumeTexture)
  bool paged = false;          // a brick pool and page tables (PagedVolume)
};

}  // namespace thinvol::gpu
