#include "renderer/ThinPass.hpp"

#include <cstdint>
#include <cstring>

#include "PassSetup.hpp"
#include "ThinUniforms.hpp"
#include "ViewUniforms.hpp"
#include "VolumeBindings.hpp"
#include "renderer/VulkanCheck.hpp"
// SPIR-V compiled at build time from shaders/thin.{vert,frag} (cmake/Shaders.cmake).
#include "thin.frag.h"
#include "thin.vert.h"

namespace thinvol::gpu {

ThinPass::ThinPass(const Device& device, MemoryAllocator& allocator)
    : device_(device), framebuffers_(std::make_unique<TargetFramebuffers>()) {
  VkFormatProperties fp;
  vkGetPhysicalDeviceFormatProperties(device.physical(), OffscreenTarget::kFormat, &fp);
  CHECK_MSG(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT,
            "RGBA32F colour attachments are mandatory in Vulkan");
  // Background: black, alpha 0 (spec §3).
  renderPasses_[0] =
      colorRenderPass(device, 0, VK_ATTACHMENT_LOAD_OP_CLEAR, "thin pass render pass");
  renderPasses_[1] =
      colorRenderPass(device, 0b11, VK_ATTACHMENT_LOAD_OP_CLEAR, "thin pass render pass");

  // Set 0: the uniforms, the volume's pieces, the curved face normals (by
  // gl_PrimitiveID), the views (views.glsl), the brick ranges (8) and the
  // pre-integration table (9), the page table (10) and feedback (11).
  std::array<VkDescriptorSetLayoutBinding, 8> bindings{};
  bindings[0] = {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                 VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[1] = {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VolumeBinding::kMaxPieces,
                 VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[2] = {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[3] = {4, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                 VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[4] = volumeExtrasBinding(8);
  bindings[5] = volumeExtrasBinding(9);
  bindings[6] = volumeExtrasBinding(10);
  bindings[7] = volumeExtrasBinding(11);
  DescriptorSetup descriptors = singleDescriptorSet(device, bindings, "thin pass");
  setLayout_ = std::move(descriptors.setLayout);
  pipelineLayout_ = std::move(descriptors.pipelineLayout);
  pool_ = std::move(descriptors.pool);
  set_ = descriptors.set;

  vert_ = shaderModule(device, thin_vert_spv, sizeof(thin_vert_spv), "thin.vert");
  frag_ = shaderModule(device, thin_frag_spv, sizeof(thin_frag_spv), "thin.frag");

  uniforms_ =
      Buffer::create(device, allocator, sizeof(ThinUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                     MemoryUsage::Upload, "thin pass uniforms")
          .value();
  views_ =
      Buffer::create(device, allocator, sizeof(ViewsUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                     MemoryUsage::Upload, "thin pass views")
          .value();
}

ThinPass::~ThinPass() = default;

VkPipeline ThinPass::pipeline(bool manualFilter, bool multiview) {
  DeviceHandle<VkPipeline>& slot =
      pipelines_[multiview ? 1 : 0][std::size_t(volumeVariant(manualFilter, pieces_, paged_))];
  if (slot) return slot.get();

  // Specialisation constants 0, 1 and 2 (VolumeBindings.hpp).
  VolumeSpecialization specialization(manualFilter, pieces_, paged_);
  const VkSpecializationInfo& spec = specialization.info;
  const std::array<VkPipelineShaderStageCreateInfo, 2> stages{
      shaderStage(VK_SHADER_STAGE_VERTEX_BIT, vert_.get()),
      shaderStage(VK_SHADER_STAGE_FRAGMENT_BIT, frag_.get(), &spec)};

  // Two streams: geometry + frame (edited with M_curv), front/back/offset + overlay.
  std::array<VkVertexInputBindingDescription, 2> vb{{
      {0, sizeof(ShellVertex), VK_VERTEX_INPUT_RATE_VERTEX},
      {1, sizeof(ShellVertexParams), VK_VERTEX_INPUT_RATE_VERTEX},
  }};
  std::array<VkVertexInputAttributeDescription, 7> va{{
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(ShellVertex, flat)},
      {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(ShellVertex, curved)},
      {2, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(ShellVertex, x)},
      {3, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(ShellVertex, y)},
      {4, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(ShellVertex, n)},
      {5, 1, VK_FORMAT_R32G32B32_SFLOAT, offsetof(ShellVertexParams, front)},
      {6, 1, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(ShellVertexParams, overlay)},
  }};
  VkPipelineVertexInputStateCreateInfo vi{
      VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vi.vertexBindingDescriptionCount = std::uint32_t(vb.size());
  vi.pVertexBindingDescriptions = vb.data();
  vi.vertexAttributeDescriptionCount = std::uint32_t(va.size());
  vi.pVertexAttributeDescriptions = va.data();
  const FixedPipelineState fixed;

  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  info.stageCount = std::uint32_t(stages.size());
  info.pStages = stages.data();
  info.pVertexInputState = &vi;
  fixed.apply(info);
  info.layout = pipelineLayout_.get();
  info.renderPass = renderPasses_[multiview ? 1 : 0].get();
  info.subpass = 0;
  VkPipeline p = VK_NULL_HANDLE;
  CHECK_VK(vkCreateGraphicsPipelines(device_.handle(), VK_NULL_HANDLE, 1, &info, nullptr, &p));
  device_.setName(
      p, VK_OBJECT_TYPE_PIPELINE,
      std::string(manualFilter ? "thin pass (shader trilinear" : "thin pass (hardware trilinear") +
          (paged_ ? ", paged" : "") + (multiview ? ", multiview)" : ")"));
  slot = DeviceHandle<VkPipeline>(device_.handle(), p, vkDestroyPipeline);
  return p;
}

void ThinPass::bind(const VolumeBinding& volume, const ShellGeometry& shell) {
  manualFilter_ = !(hardwareTrilinear_ && volume.hardwareFilter);
  pieces_ = volume.pieces;
  paged_ = volume.paged;
  VkDescriptorBufferInfo ub{uniforms_.handle(), 0, sizeof(ThinUniforms)};
  const auto& img = volume.images;
  VkDescriptorBufferInfo sb{shell.faceNormals(), 0, shell.faceNormalsBytes()};
  VkDescriptorBufferInfo vb{views_.handle(), 0, sizeof(ViewsUniforms)};
  std::array<VkWriteDescriptorSet, 8> w{};
  for (auto& x : w) {
    x.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    x.dstSet = set_;
    x.descriptorCount = 1;
  }
  w[0].dstBinding = 0;
  w[0].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  w[0].pBufferInfo = &ub;
  w[1].dstBinding = 1;
  w[1].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  w[1].descriptorCount = std::uint32_t(img.size());
  w[1].pImageInfo = img.data();
  w[2].dstBinding = 2;
  w[2].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  w[2].pBufferInfo = &sb;
  w[3].dstBinding = 4;
  w[3].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  w[3].pBufferInfo = &vb;
  writeVolumeExtras(std::span<VkWriteDescriptorSet, 4>(w.data() + 4, 4), volume);
  vkUpdateDescriptorSets(device_.handle(), std::uint32_t(w.size()), w.data(), 0, nullptr);
}

void ThinPass::setUniforms(const ThinUniforms& u) {
  std::memcpy(uniforms_.mapped(), &u, sizeof(u));
}

void ThinPass::setViews(const ViewsUniforms& v) {
  std::memcpy(views_.mapped(), &v, sizeof(v));
}

void ThinPass::record(VkCommandBuffer cmd, const OffscreenTarget& target,
                      const ShellGeometry& shell, bool multiview) {
  multiview = multiview && target.layers() > 1;
  VkPipeline p = pipeline(manualFilter_, multiview);
  // Multiview: one render pass instance draws every layer (gl_ViewIndex);
  // else one per layer, the push constant naming its view.
  const int passes = multiview ? 1 : target.layers();
  for (int pass = 0; pass < passes; ++pass) {
    VkClearValue clear{};
    clear.color = {{0.0f, 0.0f, 0.0f, 0.0f}};
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = renderPasses_[multiview ? 1 : 0].get();
    begin.framebuffer = framebuffers_->get(device_, begin.renderPass, target, multiview ? 2 : pass,
                                           multiview, "thin");
    begin.renderArea = {{0, 0}, {std::uint32_t(target.width()), std::uint32_t(target.height())}};
    begin.clearValueCount = 1;
    begin.pClearValues = &clear;
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p);
    VkViewport viewport{0.0f, 0.0f, float(target.width()), float(target.height()), 0.0f, 1.0f};
    VkRect2D scissor = begin.renderArea;
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelineLayout_.get(), 0, 1,
                            &set_, 0, nullptr);
    pushFirstView(cmd, pipelineLayout_.get(), pass);
    std::array<VkBuffer, 2> vbs{shell.vertices(), shell.params()};
    std::array<VkDeviceSize, 2> offsets{0, 0};
    vkCmdBindVertexBuffers(cmd, 0, 2, vbs.data(), offsets.data());
    vkCmdBindIndexBuffer(cmd, shell.indices(), 0, VK_INDEX_TYPE_UINT32);
    // One draw of every face from index 0, so gl_PrimitiveID is the face index.
    vkCmdDrawIndexed(cmd, shell.indexCount(), 1, 0, 0, 0);
    vkCmdEndRenderPass(cmd);
  }
}

}  // namespace thinvol::gpu
