#include "CompositePass.hpp"

#include <cstring>

#include "PassSetup.hpp"
#include "ViewUniforms.hpp"
#include "renderer/VulkanCheck.hpp"
// SPIR-V compiled at build time from shaders/composite.{vert,frag}.
#include "composite.frag.h"
#include "composite.vert.h"

namespace thinvol::gpu {

CompositePass::CompositePass(const Device& device, MemoryAllocator& allocator, VkBuffer views)
    : device_(device) {
  // Every pixel is written: nothing to load.
  renderPasses_[0] =
      colorRenderPass(device, 0, VK_ATTACHMENT_LOAD_OP_DONT_CARE, "composite render pass");
  renderPasses_[1] =
      colorRenderPass(device, 0b11, VK_ATTACHMENT_LOAD_OP_DONT_CARE, "composite render pass");
  // Set 0: the thin layer, the miniature layer, the uniforms, the views (views.glsl).
  std::array<VkDescriptorSetLayoutBinding, 4> bindings{};
  bindings[0] = {0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                 nullptr};
  bindings[1] = {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                 nullptr};
  // A storage buffer, not a uniform buffer: lavapipe specialises a shader
  // on the values of uniform-buffer words its branches test (the areas
  // below change as the head moves) and keeps every variant it compiled —
  // ~1.5 MB and a JIT compile per frame.
  bindings[2] = {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[3] = {4, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, kViewSelectStages, nullptr};
  DescriptorSetup descriptors = singleDescriptorSet(device, bindings, "composite pass");
  setLayout_ = std::move(descriptors.setLayout);
  pipelineLayout_ = std::move(descriptors.pipelineLayout);
  pool_ = std::move(descriptors.pool);
  set_ = descriptors.set;
  vert_ = shaderModule(device, composite_vert_spv, sizeof(composite_vert_spv), "composite.vert");
  frag_ = shaderModule(device, composite_frag_spv, sizeof(composite_frag_spv), "composite.frag");
  // texelFetch only; the sampler is required by the descriptor type.
  sampler_ = nearestSampler(device, "composite sampler");

  uniforms_ =
      Buffer::create(device, allocator, sizeof(CompositeUniforms),
                     VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryUsage::Upload, "composite uniforms")
          .value();
  VkDescriptorBufferInfo ub{uniforms_.handle(), 0, sizeof(CompositeUniforms)};
  VkDescriptorBufferInfo vb{views, 0, sizeof(ViewsUniforms)};
  std::array<VkWriteDescriptorSet, 2> w{};
  for (auto& x : w) {
    x.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    x.dstSet = set_;
    x.descriptorCount = 1;
    x.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  }
  w[0].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  w[0].dstBinding = 2;
  w[0].pBufferInfo = &ub;
  w[1].dstBinding = 4;
  w[1].pBufferInfo = &vb;
  vkUpdateDescriptorSets(device.handle(), std::uint32_t(w.size()), w.data(), 0, nullptr);
}

CompositePass::~CompositePass() = default;

void CompositePass::setUniforms(const CompositeUniforms& u) {
  std::memcpy(uniforms_.mapped(), &u, sizeof(u));
}

VkPipeline CompositePass::pipeline(bool multiview) {
  DeviceHandle<VkPipeline>& slot = pipelines_[multiview ? 1 : 0];
  if (slot) return slot.get();
  const std::array<VkPipelineShaderStageCreateInfo, 2> stages{
      shaderStage(VK_SHADER_STAGE_VERTEX_BIT, vert_.get()),
      shaderStage(VK_SHADER_STAGE_FRAGMENT_BIT, frag_.get())};
  VkPipelineVertexInputStateCreateInfo vi{
      VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  const FixedPipelineState fixed;
  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  info.stageCount = std::uint32_t(stages.size());
  info.pStages = stages.data();
  info.pVertexInputState = &vi;
  fixed.apply(info);
  info.layout = pipelineLayout_.get();
  info.renderPass = renderPasses_[multiview ? 1 : 0].get();
  VkPipeline p = VK_NULL_HANDLE;
  CHECK_VK(vkCreateGraphicsPipelines(device_.handle(), VK_NULL_HANDLE, 1, &info, nullptr, &p));
  device_.setName(p, VK_OBJECT_TYPE_PIPELINE,
                  multiview ? "composite pass (multiview)" : "composite pass");
  slot = DeviceHandle<VkPipeline>(device_.handle(), p, vkDestroyPipeline);
  return p;
}

void CompositePass::record(VkCommandBuffer cmd, const OffscreenTarget& target,
                           const OffscreenTarget& thin, const OffscreenTarget& mini,
                           bool multiview) {
  CHECK(thin.layers() == target.layers() && mini.layers() == target.layers());
  if (boundThin_ != thin.serial() || boundMini_ != mini.serial()) {
    std::array<VkDescriptorImageInfo, 2> img{{
        {sampler_.get(), thin.arrayView(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {sampler_.get(), mini.arrayView(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
    }};
    std::array<VkWriteDescriptorSet, 2> w{};
    for (std::size_t i = 0; i < w.size(); ++i) {
      w[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      w[i].dstSet = set_;
      w[i].dstBinding = std::uint32_t(i);
      w[i].descriptorCount = 1;
      w[i].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
      w[i].pImageInfo = &img[i];
    }
    vkUpdateDescriptorSets(device_.handle(), std::uint32_t(w.size()), w.data(), 0, nullptr);
    boundThin_ = thin.serial();
    boundMini_ = mini.serial();
  }
  // The layers, from the thin and classical passes' writes (they leave them
  // in TRANSFER_SRC_OPTIMAL) to sampling; the next frame's passes start
  // from UNDEFINED.
  std::array<VkImageMemoryBarrier, 2> in{};
  std::size_t k = 0;
  for (const OffscreenTarget* layer : {&thin, &mini})
    in[k++] =
        layerBarrier(layer->image(), 0, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                     VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                     VK_ACCESS_SHADER_READ_BIT, std::uint32_t(layer->layers()));
  vkCmdPipelineBarrier(
      cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
      VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, 0, nullptr, 0, nullptr, std::uint32_t(in.size()),
      in.data());

  multiview = multiview && target.layers() > 1;
  VkPipeline p = pipeline(multiview);
  const int passes = multiview ? 1 : target.layers();
  for (int pass = 0; pass < passes; ++pass) {
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = renderPasses_[multiview ? 1 : 0].get();
    begin.framebuffer = framebuffers_.get(device_, begin.renderPass, target, multiview ? 2 : pass,
                                          multiview, "composite");
    begin.renderArea = {{0, 0}, {std::uint32_t(target.width()), std::uint32_t(target.height())}};
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p);
    VkViewport viewport{0.0f, 0.0f, float(target.width()), float(target.height()), 0.0f, 1.0f};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &begin.renderArea);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelineLayout_.get(), 0, 1,
                            &set_, 0, nullptr);
    pushFirstView(cmd, pipelineLayout_.get(), pass);
    vkCmdDraw(cmd, 6, 1, 0, 0);  // the full-screen quad (composite.vert)
    vkCmdEndRenderPass(cmd);
  }
}

}  // namespace thinvol::gpu
