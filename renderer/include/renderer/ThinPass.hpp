// The thin-volume pass (paper Sect. 5.1): M_flat rasterised as the proxy
// geometry; per fragment, the interpolated frame C_p turns the view ray into
// r = C_p r̄ (Eq. (7)), and the segment [-front, back] along it through the
// curved point is marched in the volume (Eq. (8)), in the modes of spec §3.
// Owns its render passes (one view, multiview), pipelines, descriptor set,
// uniform buffers (its parameters, the frame's views) and framebuffers;
// the frame's timestamps are the Renderer's.
#pragma once

#include <array>
#include <memory>

#include "renderer/OffscreenTarget.hpp"
#include "renderer/ShellGeometry.hpp"
#include "renderer/VolumeBinding.hpp"

namespace thinvol::gpu {

class TargetFramebuffers;
struct ThinUniforms;
struct ViewsUniforms;

class ThinPass {
 public:
  ThinPass(const Device& device, MemoryAllocator& allocator);
  ~ThinPass();
  ThinPass(const ThinPass&) = delete;
  ThinPass& operator=(const ThinPass&) = delete;

  // Hardware trilinear filtering is faster but filters with reduced-precision
  // weights (8-bit fractions on llvmpipe's R8 path and on most GPUs), which
  // moves iso hits by visible amounts; the default interpolates the eight
  // texels in float in the shader, equal to the CPU reference. Takes effect
  // at the next bind().
  void setHardwareTrilinear(bool on) { hardwareTrilinear_ = on; }

  // Points the descriptor set at the volume and the shell (call again after
  // either is replaced).
  void bind(const VolumeBinding& volume, const ShellGeometry& shell);
  void setUniforms(const ThinUniforms& u);
  void setViews(const ViewsUniforms& v);
  // The views block setViews writes (the composite pass reads it too).
  VkBuffer viewsBuffer() const { return views_.handle(); }
  // Records the pass for the target's views (one per layer): with multiview
  // one render pass draws every layer, else one render pass per layer.
  void record(VkCommandBuffer cmd, const OffscreenTarget& target, const ShellGeometry& shell,
              bool multiview);

 private:
  const Device& device_;
  // [0]: one view per render pass, [1]: multiview over two layers.
  std::array<DeviceHandle<VkRenderPass>, 2> renderPasses_;
  DeviceHandle<VkDescriptorSetLayout> setLayout_;
  DeviceHandle<VkPipelineLayout> pipelineLayout_;
  DeviceHandle<VkShaderModule> vert_, frag_;
  // [multiview][0: hardware trilinear filtering, 1: eight texel fetches in the
  // shader; + 2: a volume in several texture pieces; + 4: paged].
  std::array<std::array<DeviceHandle<VkPipeline>, 8>, 2> pipelines_;
  DeviceHandle<VkDescriptorPool> pool_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  Buffer uniforms_, views_;
  bool manualFilter_ = true;
  bool pieces_ = false;
  bool paged_ = false;
  bool hardwareTrilinear_ = false;
  // Framebuffers of the current target (src/PassSetup.hpp).
  std::unique_ptr<TargetFramebuffers> framebuffers_;

  VkPipeline pipeline(bool manualFilter, bool multiview);
};

}  // namespace thinvol::gpu
