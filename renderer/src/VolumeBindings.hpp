// The volume's descriptors both passes share: the texture pieces (binding 1,
// an array of VolumeTexture::kMaxPieces; unused slots repeat piece 0), the
// min/max brick ranges (8) and the pre-integration table (9), storage
// buffers read by shaders/skipping.glsl and shaders/preintegration.glsl.
#pragma once

#include <array>

#include "renderer/VolumeTexture.hpp"

namespace thinvol::gpu {

inline VkDescriptorSetLayoutBinding volumeExtrasBinding(std::uint32_t binding) {
  return {binding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
}

inline std::array<VkDescriptorImageInfo, VolumeTexture::kMaxPieces> volumePieceInfos(
    const VolumeTexture& volume) {
  std::array<VkDescriptorImageInfo, VolumeTexture::kMaxPieces> info{};
  for (int i = 0; i < VolumeTexture::kMaxPieces; ++i)
    info[std::size_t(i)] = {volume.sampler(), volume.pieceView(i < volume.pieceCount() ? i : 0),
                            VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  return info;
}

// Fills two writes (dstSet, sType and count already set) for bindings 8, 9.
inline void writeVolumeExtras(VkWriteDescriptorSet& bricks, VkWriteDescriptorSet& table,
                              const VkDescriptorBufferInfo& brickInfo,
                              const VkDescriptorBufferInfo& tableInfo) {
  bricks.dstBinding = 8;
  bricks.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  bricks.pBufferInfo = &brickInfo;
  table.dstBinding = 9;
  table.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  table.pBufferInfo = &tableInfo;
}

// Specialisation constants of shaders/volume_sampling.glsl: 0 interpolates
// the eight texels in the shader, 1 picks among several texture pieces
// (compiled out for one texture: even an unused branch slows llvmpipe 4x).
struct VolumeSpecialization {
  std::array<VkBool32, 2> values{};
  std::array<VkSpecializationMapEntry, 2> entries{
      {{0, 0, sizeof(VkBool32)}, {1, sizeof(VkBool32), sizeof(VkBool32)}}};
  VkSpecializationInfo info{};
  VolumeSpecialization(bool manualFilter, bool pieces) {
    values = {manualFilter ? VK_TRUE : VK_FALSE, pieces ? VK_TRUE : VK_FALSE};
    info = {std::uint32_t(entries.size()), entries.data(), sizeof(values), values.data()};
  }
  VolumeSpecialization(const VolumeSpecialization&) = delete;
};

}  // namespace thinvol::gpu
