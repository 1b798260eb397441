// The thin-volume pass (paper Sect. 5.1): M_flat rasterised as the proxy
// geometry; per fragment, the interpolated frame C_p turns the view ray into
// r = C_p r̄ (Eq. (7)), and the segment [-front, back] along it through the
// curved point is marched in the volume (Eq. (8)), in the modes of spec §3.
// Owns its render pass, pipelines, descriptor set, uniform buffer and the
// timestamp queries.
#pragma once

#include <array>

#include "renderer/OffscreenTarget.hpp"
#include "renderer/ShellGeometry.hpp"
#include "renderer/VolumeTexture.hpp"

namespace thinvol::gpu {

struct ThinUniforms;

class ThinPass {
 public:
  ThinPass(const Device& device, MemoryAllocator& allocator);
  ~ThinPass();
  ThinPass(const ThinPass&) = delete;
  ThinPass& operator=(const ThinPass&) = delete;

  VkRenderPass renderPass() const { return renderPass_.get(); }

  // Hardware trilinear filtering is faster but filters with reduced-precision
  // weights (8-bit fractions on llvmpipe's R8 path and on most GPUs), which
  // moves iso hits by visible amounts; the default interpolates the eight
  // texels in float in the shader, equal to the CPU reference. Takes effect
  // at the next bind().
  void setHardwareTrilinear(bool on) { hardwareTrilinear_ = on; }

  // Points the descriptor set at the volume and the shell (call again after
  // either is replaced).
  void bind(const VolumeTexture& volume, const ShellGeometry& shell);
  void setUniforms(const ThinUniforms& u);
  // Records the pass into target, with timestamps around it when supported.
  void record(VkCommandBuffer cmd, const OffscreenTarget& target, const ShellGeometry& shell);
  // GPU time of the last recorded pass in ms (after its submission
  // finished); negative without timestamp support.
  double lastGpuMs() const;

 private:
  const Device& device_;
  DeviceHandle<VkRenderPass> renderPass_;
  DeviceHandle<VkDescriptorSetLayout> setLayout_;
  DeviceHandle<VkPipelineLayout> pipelineLayout_;
  DeviceHandle<VkShaderModule> vert_, frag_;
  // [0]: hardware trilinear filtering, [1]: eight texel fetches in the
  // shader; + 2: a volume in several texture pieces.
  std::array<DeviceHandle<VkPipeline>, 4> pipelines_;
  DeviceHandle<VkDescriptorPool> pool_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  Buffer uniforms_;
  DeviceHandle<VkQueryPool> queries_;
  bool manualFilter_ = true;
  bool pieces_ = false;
  bool hardwareTrilinear_ = false;

  VkPipeline pipeline(bool manualFilter);
};

}  // namespace thinvol::gpu
