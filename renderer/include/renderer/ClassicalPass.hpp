// The classical pass (`--context`): bounding-box ray casting of the whole
// volume in the modes of spec §3, with M_curv drawn inside it
// depth-correctly. One render pass, two subpasses: (0) M_curv rasterised
// with the same camera into an RGBA32F "hit" attachment (t of the nearest
// hit inside the cropped box, the surface's colour) with a depth test on t;
// (1) a full-screen quad whose fragments cast Camera::pixelRay's ray,
// clip it to the volume (and crop) box, read the hit as an input attachment,
// march up to it and composite the surface behind what the volume left.
// The surface carries the shell's per-vertex overlay (selections) and, with
// RenderParams::wireframe, M_curv's edges (a geometry stage hands every
// fragment its triangle's corners in pixels). Stereo: multiview over the
// target's two layers, or the render pass once per layer.
#pragma once

#include <array>

#include "renderer/OffscreenTarget.hpp"
#include "renderer/ShellGeometry.hpp"
#include "renderer/VolumeBinding.hpp"

namespace thinvol::gpu {

struct ClassicalUniforms;
struct ViewsUniforms;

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
  void bind(const VolumeBinding& volume, const ShellGeometry* shell);
  // Also decides whether M_curv is drawn (mode.w).
  void setUniforms(const ClassicalUniforms& u);
  void setViews(const ViewsUniforms& v);
  // Records the pass for the target's views (one per layer; shell null or
  // drawSurface off: no M_curv), multiview or one render pass per layer.
  // area (null: the whole target): only these pixels are written (the
  // render area and scissor; the miniature's box on screen), the rest of
  // the target is undefined.
  Result<void> record(VkCommandBuffer cmd, const OffscreenTarget& target,
                      const ShellGeometry* shell, bool multiview, const VkRect2D* area = nullptr);

 private:
  const Device& device_;
  MemoryAllocator& allocator_;
  // [0]: one view per render pass, [1]: multiview over two layers.
  std::array<DeviceHandle<VkRenderPass>, 2> renderPasses_;
  DeviceHandle<VkDescriptorSetLayout> setLayout_;
  DeviceHandle<VkPipelineLayout> pipelineLayout_;
  DeviceHandle<VkShaderModule> surfaceVert_, surfaceGeom_, surfaceFrag_, volumeVert_, volumeFrag_;
  // Indexed [multiview]; the volume's also [0: hardware trilinear, 1: shader
  // trilinear; + 2: a volume in several texture pieces].
  std::array<DeviceHandle<VkPipeline>, 2> surfacePipelines_;
  std::array<std::array<DeviceHandle<VkPipeline>, 8>, 2>
      volumePipelines_;  // VolumeBindings.hpp's variants
  DeviceHandle<VkDescriptorPool> pool_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  Buffer uniforms_, views_;
  bool manualFilter_ = true;
  bool pieces_ = false;  // the volume in several texture pieces
  bool paged_ = false;   // a paged volume
  bool hardwareTrilinear_ = false;
  bool drawSurface_ = false;
  bool multiviewGeometry_ = false;  // multiviewGeometryShader: else stereo is two-pass
  // The per-size attachments (as many layers as views under multiview, else
  // one, reused by every view) and the framebuffers over them and the
  // target: one under multiview, else one per layer.
  GpuImage hit_, depth_;
  std::array<DeviceHandle<VkFramebuffer>, 2> framebuffers_;
  std::uint64_t framebufferTarget_ = 0;
  bool framebufferMultiview_ = false;

  Result<void> ensureFramebuffers(const OffscreenTarget& target, bool multiview);
  VkPipeline surfacePipeline(bool multiview);
  VkPipeline volumePipeline(bool manualFilter, bool multiview);
  VkPipeline makePipeline(bool surface, bool manualFilter, bool multiview);
};

}  // namespace thinvol::gpu
