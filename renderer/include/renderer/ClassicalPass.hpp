// The classical pass (`--context`): bounding-box ray casting of the whole
// volume in the modes of spec §3, with M_curv drawn inside it
// depth-correctly. One render pass, two subpasses: (0) M_curv rasterised
// with the same camera into an RGBA32F "hit" attachment (t of the nearest
// hit inside the cropped box, headlight shade) with a depth test on t;
// (1) a full-screen triangle whose fragments cast Camera::pixelRay's ray,
// clip it to the volume (and crop) box, read the hit as an input attachment,
// march up to it and composite the surface behind what the volume left.
// No wireframe and no selection overlay yet.
#pragma once

#include <array>

#include "renderer/OffscreenTarget.hpp"
#include "renderer/ShellGeometry.hpp"
#include "renderer/VolumeTexture.hpp"

namespace thinvol::gpu {

struct ClassicalUniforms;

class ClassicalPass {
 public:
  static constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

  ClassicalPass(const Device& device, MemoryAllocator& allocator);
  ~ClassicalPass();
  ClassicalPass(const ClassicalPass&) = delete;
  ClassicalPass& operator=(const ClassicalPass&) = delete;

  // See ThinPass::setHardwareTrilinear.
  void setHardwareTrilinear(bool on) { hardwareTrilinear_ = on; }
  // Points the descriptor set at the volume and (optionally) the shell.
  void bind(const VolumeTexture& volume, const ShellGeometry* shell);
  // Also decides whether M_curv is drawn (mode.w).
  void setUniforms(const ClassicalUniforms& u);
  // Records the pass into target (shell null or drawSurface off: no M_curv).
  Result<void> record(VkCommandBuffer cmd, const OffscreenTarget& target,
                      const ShellGeometry* shell);
  // GPU time of the last recorded pass in ms; negative without timestamps.
  double lastGpuMs() const;

 private:
  const Device& device_;
  MemoryAllocator& allocator_;
  DeviceHandle<VkRenderPass> renderPass_;
  DeviceHandle<VkDescriptorSetLayout> setLayout_;
  DeviceHandle<VkPipelineLayout> pipelineLayout_;
  DeviceHandle<VkShaderModule> surfaceVert_, surfaceFrag_, volumeVert_, volumeFrag_;
  DeviceHandle<VkPipeline> surfacePipeline_;
  // [0]: hardware trilinear filtering, [1]: eight texel fetches in the shader.
  std::array<DeviceHandle<VkPipeline>, 4> volumePipelines_;  // + 2: several texture pieces
  DeviceHandle<VkDescriptorPool> pool_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  Buffer uniforms_;
  DeviceHandle<VkQueryPool> queries_;
  bool manualFilter_ = true;
  bool pieces_ = false;  // the volume in several texture pieces
  bool hardwareTrilinear_ = false;
  bool drawSurface_ = false;
  // The per-size attachments and the framebuffer over them and the target.
  GpuImage hit_, depth_;
  DeviceHandle<VkFramebuffer> framebuffer_;
  VkImageView framebufferTarget_ = VK_NULL_HANDLE;
  int width_ = 0, height_ = 0;

  Result<void> ensureFramebuffer(const OffscreenTarget& target);
  VkPipeline volumePipeline(bool manualFilter);
  VkPipeline makePipeline(bool surface, bool manualFilter);
};

}  // namespace thinvol::gpu
