// Pieces every pass builds the same way: shader modules from the SPIR-V
// compiled into the binary, one descriptor set with its layout, pipeline
// layout and pool, and a pair of timestamp queries.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "renderer/Device.hpp"
#include "renderer/DeviceHandle.hpp"
#include "renderer/OffscreenTarget.hpp"

namespace thinvol::gpu {

DeviceHandle<VkShaderModule> shaderModule(const Device& device, const std::uint32_t* code,
                                          std::size_t bytes, const char* name);

struct DescriptorSetup {
  DeviceHandle<VkDescriptorSetLayout> setLayout;
  DeviceHandle<VkPipelineLayout> pipelineLayout;
  DeviceHandle<VkDescriptorPool> pool;
  VkDescriptorSet set = VK_NULL_HANDLE;
};

// One descriptor set of the given bindings, a pipeline layout holding it
// and the views' push constant (shaders/views.glsl: the first view index,
// vertex to fragment stages), and a pool sized for exactly that set;
// objects named "<name> ...".
DescriptorSetup singleDescriptorSet(const Device& device,
                                    std::span<const VkDescriptorSetLayoutBinding> bindings,
                                    const std::string& name);

// The push constant range of views.glsl, and its value for a pass.
constexpr VkShaderStageFlags kViewSelectStages =
    VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_GEOMETRY_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
void pushFirstView(VkCommandBuffer cmd, VkPipelineLayout layout, std::int32_t firstView);

// A render pass's VkRenderPassMultiviewCreateInfo: every subpass draws the
// views in viewMask (0: multiview off).
struct MultiviewInfo {
  VkRenderPassMultiviewCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_MULTIVIEW_CREATE_INFO};
  std::array<std::uint32_t, 2> masks{};
  // Chains into create when viewMask != 0; subpasses: how many.
  void apply(VkRenderPassCreateInfo& create, std::uint32_t viewMask, std::uint32_t subpasses);
};

// One pipeline stage: the module's "main", with optional specialisation.
VkPipelineShaderStageCreateInfo shaderStage(VkShaderStageFlagBits stage, VkShaderModule module,
                                            const VkSpecializationInfo* spec = nullptr);

// A nearest-filtering, clamp-to-edge sampler (named): what a
// COMBINED_IMAGE_SAMPLER descriptor read only by texelFetch needs.
DeviceHandle<VkSampler> nearestSampler(const Device& device, const std::string& name);

// A framebuffer over the given views (named).
DeviceHandle<VkFramebuffer> framebuffer(const Device& device, VkRenderPass renderPass,
                                        std::span<const VkImageView> views, int width, int height,
                                        const std::string& name);

// A render pass of one OffscreenTarget::kFormat colour attachment, left in
// TRANSFER_SRC_OPTIMAL for the readback copy (or the copy into external
// images), ordered after earlier transfers/shader reads of the image and
// before the readback; viewMask 0: one view per render pass, 0b11:
// multiview over two layers. loadOp: CLEAR (a background) or DONT_CARE
// (every pixel is written). Named "<name>" or "<name> (multiview)".
DeviceHandle<VkRenderPass> colorRenderPass(const Device& device, std::uint32_t viewMask,
                                           VkAttachmentLoadOp loadOp, const std::string& name);

// The framebuffers of one colour pass into an OffscreenTarget: slots 0, 1
// for a layer each, 2 for multiview over the array; remade when the target
// changes. Named "<name> framebuffer (layer i | multiview)".
class TargetFramebuffers {
 public:
  VkFramebuffer get(const Device& device, VkRenderPass renderPass, const OffscreenTarget& target,
                    int slot, bool multiview, const std::string& name);

 private:
  std::array<DeviceHandle<VkFramebuffer>, 3> framebuffers_;
  std::uint64_t target_ = 0;
};

// A layout transition of layers [layer, layer + layerCount) of a colour image.
VkImageMemoryBarrier layerBarrier(VkImage image, std::uint32_t layer, VkImageLayout from,
                                  VkImageLayout to, VkAccessFlags srcAccess,
                                  VkAccessFlags dstAccess, std::uint32_t layerCount = 1);

// The fixed-function state every pipeline of the passes shares: triangle
// lists, one dynamic viewport and scissor, no culling (M_flat and M_curv are
// seen from both sides), one sample, one colour attachment written whole
// without blending. Holds pointers into itself: build it in place.
struct FixedPipelineState {
  FixedPipelineState();
  FixedPipelineState(const FixedPipelineState&) = delete;
  FixedPipelineState& operator=(const FixedPipelineState&) = delete;
  // Points info's input-assembly, viewport, rasterisation, multisample,
  // colour-blend and dynamic states here.
  void apply(VkGraphicsPipelineCreateInfo& info) const;

  VkPipelineInputAssemblyStateCreateInfo ia{
      VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  VkPipelineRasterizationStateCreateInfo rs{
      VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  VkPipelineColorBlendAttachmentState blend{};
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  std::array<VkDynamicState, 2> dyn{VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
};

// Two timestamp queries (start, end), or an empty handle when the queue has
// no timestamps.
DeviceHandle<VkQueryPool> timestampQueries(const Device& device, const std::string& name);

}  // namespace thinvol::gpu
