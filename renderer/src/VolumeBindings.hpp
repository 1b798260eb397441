// The volume's descriptors both passes share (VolumeBinding): the texture
// pieces or the brick pool (binding 1, an array of VolumeBinding::kMaxPieces;
// unused slots repeat the first), the min/max brick ranges (8), the
// pre-integration table (9), the page table (10) and the page feedback
// (11), storage buffers read by shaders/skipping.glsl,
// shaders/preintegration.glsl and shaders/paged_sampling.glsl.
#pragma once

#include <array>
#include <span>

#include "renderer/VolumeBinding.hpp"

namespace thinvol::gpu {

inline VkDescriptorSetLayoutBinding volumeExtrasBinding(std::uint32_t binding) {
  return {binding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
}

// Fills four writes (dstSet, sType and count already set) for bindings 8-11.
inline void writeVolumeExtras(std::span<VkWriteDescriptorSet, 4> w, const VolumeBinding& v) {
  const std::array<const VkDescriptorBufferInfo*, 4> info{&v.bricks, &v.table, &v.pageTable,
                                                          &v.feedback};
  for (std::size_t i = 0; i < 4; ++i) {
    w[i].dstBinding = std::uint32_t(8 + i);
    w[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w[i].pBufferInfo = info[i];
  }
}

// Specialisation constants of shaders/volume_sampling.glsl: 0 interpolates
// the eight texels in the shader, 1 picks among several texture pieces, 2
// samples through the page tables (compiled out when off: even an unused
// branch slows llvmpipe 4x).
struct VolumeSpecialization {
  std::array<VkBool32, 3> values{};
  std::array<VkSpecializationMapEntry, 3> entries{{{0, 0, sizeof(VkBool32)},
                                                   {1, sizeof(VkBool32), sizeof(VkBool32)},
                                                   {2, 2 * sizeof(VkBool32), sizeof(VkBool32)}}};
  VkSpecializationInfo info{};
  VolumeSpecialization(bool manualFilter, bool pieces, bool paged) {
    values = {manualFilter ? VK_TRUE : VK_FALSE, pieces ? VK_TRUE : VK_FALSE,
              paged ? VK_TRUE : VK_FALSE};
    info = {std::uint32_t(entries.size()), entries.data(), sizeof(values), values.data()};
  }
  VolumeSpecialization(const VolumeSpecialization&) = delete;
};

// The pipeline variant's slot: [0, 1] filter, + 2 pieces, + 4 paged.
inline int volumeVariant(bool manualFilter, bool pieces, bool paged) {
  return (manualFilter ? 1 : 0) + (pieces ? 2 : 0) + (paged ? 4 : 0);
}

}  // namespace thinvol::gpu
