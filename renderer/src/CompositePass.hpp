// The world-in-miniature's composite pass (Frame::miniature): a full-screen
// pass that writes the renderer's target from the thin layer (the thin view,
// rendered alone) and the miniature layer (the classical view of the volume
// rendered at the views mapped into volume coordinates: the same pixel
// rays). Per pixel it orders by distance along the pixel's ray (a) the
// panel, M_flat's plane z = 0 (spec §2) where the thin layer has alpha > 0,
// (b) the entry of the (cropped) volume box, (c) the pedestal box, opaque
// and lit grey, and (d) the box's outline, analytically from the
// similarity, and composites them front to back (premultiplied "over").
// Stereo: multiview over the target's two layers, or a pass per layer.
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "PassSetup.hpp"
#include "renderer/OffscreenTarget.hpp"

namespace thinvol::gpu {

// shaders/composite.frag's block (std140: only vec4/mat4 members). The
// "frame" is the views' frame relative to M_flat's box centre.
struct CompositeUniforms {
  glm::mat4 indexFromFrame;   // affine: frame -> volume index coordinates
  glm::mat4 volumeFromFrame;  // affine: frame -> volume physical, relative to its centre
  glm::vec4 dims;             // xyz: voxel-centre box [0, dims - 1] (index)
  glm::vec4 spacing;  // xyz: mm per index step along each index axis; w: world mm per volume mm
  glm::vec4 cropLo, cropHi;  // volume physical, relative to the centre
  glm::vec4 pedestalLo, pedestalHi;
  glm::vec4 light;          // xyz: unit light direction (volume); w: ambient
  glm::vec4 pedestalColor;  // rgb: the grey
  glm::vec4 outlineColor;   // premultiplied
  glm::ivec4 flags;         // crop on, pedestal on, outline on, -
  glm::vec4 plane;          // x: z of M_flat's plane in the frame
  glm::vec4 miniArea;       // pixels x0, y0, x1, y1: where the miniature layer was written
  glm::vec4 screenArea;     // pixels x0, y0, x1, y1: outside, the thin layer alone
};
static_assert(sizeof(CompositeUniforms) == 2 * 64 + 13 * 16);

class CompositePass {
 public:
  // views: the thin pass's views block (ThinPass::viewsBuffer, the same
  // views in the same frame), outliving this pass.
  CompositePass(const Device& device, MemoryAllocator& allocator, VkBuffer views);
  ~CompositePass();
  CompositePass(const CompositePass&) = delete;
  CompositePass& operator=(const CompositePass&) = delete;

  void setUniforms(const CompositeUniforms& u);
  // Records the barriers that make the two layers (as the thin and the
  // classical passes leave them) readable, and the pass into target.
  void record(VkCommandBuffer cmd, const OffscreenTarget& target, const OffscreenTarget& thin,
              const OffscreenTarget& mini, bool multiview);

 private:
  const Device& device_;
  // [0]: one view per render pass, [1]: multiview over two layers.
  std::array<DeviceHandle<VkRenderPass>, 2> renderPasses_;
  std::array<DeviceHandle<VkPipeline>, 2> pipelines_;
  DeviceHandle<VkDescriptorSetLayout> setLayout_;
  DeviceHandle<VkPipelineLayout> pipelineLayout_;
  DeviceHandle<VkShaderModule> vert_, frag_;
  DeviceHandle<VkDescriptorPool> pool_;
  DeviceHandle<VkSampler> sampler_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  Buffer uniforms_;
  std::uint64_t boundThin_ = 0, boundMini_ = 0;
  TargetFramebuffers framebuffers_;

  VkPipeline pipeline(bool multiview);
};

}  // namespace thinvol::gpu
