// The volume on the GPU: one 3-D texture in its stored precision (R8/R16
// UNORM, R16 SNORM, R32 SFLOAT), or, when a dimension exceeds the image
// limit or one texture the byte limit, a grid of up to kMaxPieces textures
// that share one voxel with their neighbours (bricking: trilinear sampling
// across a seam is exact, shaders/volume_sampling.glsl picks the piece by
// position). Uploaded through a staging buffer of at most ~32 MiB. Beside
// it: the min/max brick ranges for empty-space skipping (storage buffer)
// and the pre-integration table of the current transfer function.
// The shader multiplies a sample by valueScale() to get data units back.
#pragma once

#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/Buffer.hpp"
#include "renderer/GpuImage.hpp"
#include "renderer/VolumeBinding.hpp"
#include "scene/Preintegration.hpp"
#include "scene/RenderParams.hpp"
#include "scene/Volume.hpp"

namespace thinvol::gpu {

struct MarchUniforms;

// The texture format of a voxel type, and the factor back to data units.
VkFormat volumeTextureFormat(VoxelType type, float& scale);

// Limits of one texture piece; 0 takes the device's (maxImageDimension3D,
// and for bytes its device-local budget).
struct VolumeTextureLimits {
  std::uint32_t maxDim = 0;
  VkDeviceSize maxPieceBytes = 0;
};

class VolumeTexture {
 public:
  static constexpr int kMaxPieces = VolumeBinding::kMaxPieces;
  // The page table block's fixed part (shaders/paged_sampling.glsl): the
  // size of the stand-in bound at binding 10.
  static constexpr VkDeviceSize kNoPageTableBytes = 1024;

  VolumeTexture() = default;
  // Unsupported "volume too large for the GPU: ..." when it needs more than
  // kMaxPieces pieces or the pieces exceed the device-local budget.
  static Result<VolumeTexture> upload(const Device& device, MemoryAllocator& allocator,
                                      const Volume& volume, const VolumeTextureLimits& limits = {});
  VolumeTexture(VolumeTexture&&) noexcept = default;
  VolumeTexture& operator=(VolumeTexture&&) noexcept = default;
  VolumeTexture(const VolumeTexture&) = delete;
  VolumeTexture& operator=(const VolumeTexture&) = delete;

  int pieceCount() const { return int(pieces_.size()); }
  VkImageView pieceView(int i) const { return pieces_[std::size_t(i)].view(); }
  VkImageView view() const { return pieceView(0); }
  VkSampler sampler() const { return sampler_.get(); }
  glm::ivec3 dims() const { return dims_; }
  glm::ivec3 pieceGrid() const { return pieceGrid_; }
  float valueScale() const { return valueScale_; }
  // Whether the format filters linearly; if not the shader interpolates the
  // eight texels itself.
  bool hardwareFilter() const { return hardwareFilter_; }

  // The (min, max) per brick (binding 8), and the pre-integration table
  // (binding 9): the descriptors the passes write.
  VkDescriptorBufferInfo brickRanges() const { return {bricks_.handle(), 0, bricks_.size()}; }
  VkDescriptorBufferInfo preintegration() const { return {table_.handle(), 0, table_.size()}; }
  bool hasBricks() const { return brickCount_.x > 0; }

  // Before a render with p: rebuilds the pre-integration table when p needs
  // one that differs from the current (dvr with p.preintegrated), and fills
  // the uniforms the march reads (skipping, pieces, table, thickness).
  void prepare(const RenderParams& p, double minSpacing, MarchUniforms& u);
  // Everything the passes bind (binding 10: a stand-in).
  VolumeBinding binding() const;
  // The feedback counters (x: 0, y: pixels whose march skipped empty
  // bricks): zeroed before a frame, read after it.
  Buffer& feedbackBuffer() { return feedback_; }

 private:
  std::vector<GpuImage> pieces_;
  DeviceHandle<VkSampler> sampler_;
  Buffer bricks_;
  Buffer noPages_;   // binding 10 of the paged variant, unread
  Buffer feedback_;  // binding 11: the frame's skipping count
  Buffer table_;    // host-visible: rewritten when the transfer function changes
  PreintegrationTable tableCpu_;
  glm::ivec3 dims_{0}, pieceGrid_{1}, pieceCells_{1};
  glm::ivec3 brickCount_{0};
  int brickSize_ = 16;
  float valueScale_ = 1.0f;
  bool hardwareFilter_ = true;
};

}  // namespace thinvol::gpu
