// The volume as one 3-D texture in its stored precision (R8/R16 UNORM, R16
// SNORM, R32 SFLOAT), uploaded through a staging buffer in slabs of slices.
// The shader multiplies a sample by valueScale() to get data units back.
#pragma once

#include <glm/glm.hpp>

#include "renderer/Buffer.hpp"
#include "renderer/GpuImage.hpp"
#include "scene/Volume.hpp"

namespace thinvol::gpu {

class VolumeTexture {
 public:
  VolumeTexture() = default;
  // Unsupported "volume too large for the GPU (bricking not implemented yet)"
  // when a dimension exceeds maxImageDimension3D or the bytes exceed the
  // device-local budget.
  static Result<VolumeTexture> upload(const Device& device, MemoryAllocator& allocator,
                                      const Volume& volume);
  VolumeTexture(VolumeTexture&&) noexcept = default;
  VolumeTexture& operator=(VolumeTexture&&) noexcept = default;
  VolumeTexture(const VolumeTexture&) = delete;
  VolumeTexture& operator=(const VolumeTexture&) = delete;

  VkImageView view() const { return image_.view(); }
  VkSampler sampler() const { return sampler_.get(); }
  glm::ivec3 dims() const { return dims_; }
  float valueScale() const { return valueScale_; }
  // Whether the format filters linearly; if not the shader interpolates the
  // eight texels itself.
  bool hardwareFilter() const { return hardwareFilter_; }

 private:
  GpuImage image_;
  DeviceHandle<VkSampler> sampler_;
  glm::ivec3 dims_{0};
  float valueScale_ = 1.0f;
  bool hardwareFilter_ = true;
};

}  // namespace thinvol::gpu
