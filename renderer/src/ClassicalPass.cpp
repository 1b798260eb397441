#include "renderer/ClassicalPass.hpp"

#include <cstdint>
#include <cstring>

#include "ClassicalUniforms.hpp"
#include "PassSetup.hpp"
#include "VolumeBindings.hpp"
#include "renderer/VulkanCheck.hpp"
// SPIR-V compiled at build time from shaders/classical*.{vert,frag}.
#include "classical.frag.h"
#include "classical.vert.h"
#include "classical_surface.frag.h"
#include "classical_surface.vert.h"

namespace thinvol::gpu {

namespace {

constexpr VkFormat kHitFormat = VK_FORMAT_R32G32B32A32_SFLOAT;

// Attachments: 0 the target's colour, 1 the surface hit, 2 depth (of t).
DeviceHandle<VkRenderPass> classicalRenderPass(const Device& device) {
  std::array<VkAttachmentDescription, 3> a{};
  for (auto& x : a) {
    x.samples = VK_SAMPLE_COUNT_1_BIT;
    x.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    x.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    x.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    x.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    x.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  }
  a[0].format = OffscreenTarget::kFormat;
  a[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  a[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;  // ready for the readback copy
  a[1].format = kHitFormat;
  a[1].finalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  a[2].format = ClassicalPass::kDepthFormat;
  a[2].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;

  VkAttachmentReference hitOut{1, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkAttachmentReference depth{2, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkAttachmentReference hitIn{1, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkAttachmentReference color{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  std::array<VkSubpassDescription, 2> sp{};
  sp[0].pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sp[0].colorAttachmentCount = 1;
  sp[0].pColorAttachments = &hitOut;
  sp[0].pDepthStencilAttachment = &depth;
  std::uint32_t preserve = 0;  // the target's colour is written only in subpass 1
  sp[0].preserveAttachmentCount = 1;
  sp[0].pPreserveAttachments = &preserve;
  sp[1].pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sp[1].inputAttachmentCount = 1;
  sp[1].pInputAttachments = &hitIn;
  sp[1].colorAttachmentCount = 1;
  sp[1].pColorAttachments = &color;

  std::array<VkSubpassDependency, 3> deps{};
  // A previous frame's readback copy before this frame's writes.
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 1;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[0].srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  // The surface hit, written per pixel, read by the same pixel's ray.
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = 1;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstAccessMask = VK_ACCESS_INPUT_ATTACHMENT_READ_BIT;
  deps[1].dependencyFlags = VK_DEPENDENCY_BY_REGION_BIT;
  // The colour before the readback copy.
  deps[2].srcSubpass = 1;
  deps[2].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[2].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[2].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[2].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[2].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;

  VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  info.attachmentCount = std::uint32_t(a.size());
  info.pAttachments = a.data();
  info.subpassCount = std::uint32_t(sp.size());
  info.pSubpasses = sp.data();
  info.dependencyCount = std::uint32_t(deps.size());
  info.pDependencies = deps.data();
  VkRenderPass rp = VK_NULL_HANDLE;
  CHECK_VK(vkCreateRenderPass(device.handle(), &info, nullptr, &rp));
  device.setName(rp, VK_OBJECT_TYPE_RENDER_PASS, "classical pass render pass");
  return DeviceHandle<VkRenderPass>(device.handle(), rp, vkDestroyRenderPass);
}

}  // namespace

ClassicalPass::ClassicalPass(const Device& device, MemoryAllocator& allocator)
    : device_(device), allocator_(allocator) {
  VkFormatProperties fp;
  vkGetPhysicalDeviceFormatProperties(device.physical(), kDepthFormat, &fp);
  CHECK_MSG(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT,
            "D32_SFLOAT depth attachments are required");
  renderPass_ = classicalRenderPass(device);

  // Set 0: uniforms, volume, curved face normals (by gl_PrimitiveID), the hit.
  // 8, 9: the brick ranges and the pre-integration table (VolumeBindings.hpp).
  std::array<VkDescriptorSetLayoutBinding, 6> bindings{};
  bindings[0] = {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                 VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[1] = {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VolumeTexture::kMaxPieces,
                 VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[2] = {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[3] = {3, VK_DESCRIPTOR_TYPE_INPUT_ATTACHMENT, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[4] = volumeExtrasBinding(8);
  bindings[5] = volumeExtrasBinding(9);
  DescriptorSetup descriptors = singleDescriptorSet(device, bindings, "classical pass");
  setLayout_ = std::move(descriptors.setLayout);
  pipelineLayout_ = std::move(descriptors.pipelineLayout);
  pool_ = std::move(descriptors.pool);
  set_ = descriptors.set;

  surfaceVert_ = shaderModule(device, classical_surface_vert_spv,
                              sizeof(classical_surface_vert_spv), "classical_surface.vert");
  surfaceFrag_ = shaderModule(device, classical_surface_frag_spv,
                              sizeof(classical_surface_frag_spv), "classical_surface.frag");
  volumeVert_ =
      shaderModule(device, classical_vert_spv, sizeof(classical_vert_spv), "classical.vert");
  volumeFrag_ =
      shaderModule(device, classical_frag_spv, sizeof(classical_frag_spv), "classical.frag");

  uniforms_ = Buffer::create(device, allocator, sizeof(ClassicalUniforms),
                             VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryUsage::Upload,
                             "classical pass uniforms")
                  .value();

  queries_ = timestampQueries(device, "classical pass");
}

ClassicalPass::~ClassicalPass() = default;

VkPipeline ClassicalPass::makePipeline(bool surface, bool manualFilter) {
  // Specialisation constants 0 and 1 of volume_sampling.glsl (VolumeBindings.hpp).
  VolumeSpecialization specialization(manualFilter, pieces_);
  const VkSpecializationInfo& spec = specialization.info;
  std::array<VkPipelineShaderStageCreateInfo, 2> stages{};
  stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = surface ? surfaceVert_.get() : volumeVert_.get();
  stages[0].pName = "main";
  stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = surface ? surfaceFrag_.get() : volumeFrag_.get();
  stages[1].pName = "main";
  if (!surface) stages[1].pSpecializationInfo = &spec;

  // The surface reads only the curved position of stream 0; the full-screen
  // triangle has no vertex input.
  VkVertexInputBindingDescription vb{0, sizeof(ShellVertex), VK_VERTEX_INPUT_RATE_VERTEX};
  VkVertexInputAttributeDescription va{0, 0, VK_FORMAT_R32G32B32_SFLOAT,
                                       offsetof(ShellVertex, curved)};
  VkPipelineVertexInputStateCreateInfo vi{
      VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  if (surface) {
    vi.vertexBindingDescriptionCount = 1;
    vi.pVertexBindingDescriptions = &vb;
    vi.vertexAttributeDescriptionCount = 1;
    vi.pVertexAttributeDescriptions = &va;
  }
  VkPipelineInputAssemblyStateCreateInfo ia{
      VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1;
  vp.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo rs{
      VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;  // M_curv is seen from both sides
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  // Subpass 0 keeps the nearest t (gl_FragDepth = t / range).
  VkPipelineDepthStencilStateCreateInfo dss{
      VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  dss.depthTestEnable = VK_TRUE;
  dss.depthWriteEnable = VK_TRUE;
  dss.depthCompareOp = VK_COMPARE_OP_LESS;
  VkPipelineColorBlendAttachmentState blend{};
  blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                         VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = 1;
  cb.pAttachments = &blend;
  std::array<VkDynamicState, 2> dyn{VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dy.dynamicStateCount = std::uint32_t(dyn.size());
  dy.pDynamicStates = dyn.data();

  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  info.stageCount = std::uint32_t(stages.size());
  info.pStages = stages.data();
  info.pVertexInputState = &vi;
  info.pInputAssemblyState = &ia;
  info.pViewportState = &vp;
  info.pRasterizationState = &rs;
  info.pMultisampleState = &ms;
  info.pDepthStencilState = surface ? &dss : nullptr;
  info.pColorBlendState = &cb;
  info.pDynamicState = &dy;
  info.layout = pipelineLayout_.get();
  info.renderPass = renderPass_.get();
  info.subpass = surface ? 0 : 1;
  VkPipeline p = VK_NULL_HANDLE;
  CHECK_VK(vkCreateGraphicsPipelines(device_.handle(), VK_NULL_HANDLE, 1, &info, nullptr, &p));
  device_.setName(p, VK_OBJECT_TYPE_PIPELINE,
                  surface        ? "classical pass (M_curv hits)"
                  : manualFilter ? "classical pass (shader trilinear)"
                                 : "classical pass (hardware trilinear)");
  return p;
}

VkPipeline ClassicalPass::volumePipeline(bool manualFilter) {
  DeviceHandle<VkPipeline>& slot = volumePipelines_[(manualFilter ? 1 : 0) + (pieces_ ? 2 : 0)];
  if (!slot)
    slot = DeviceHandle<VkPipeline>(device_.handle(), makePipeline(false, manualFilter),
                                    vkDestroyPipeline);
  return slot.get();
}

void ClassicalPass::bind(const VolumeTexture& volume, const ShellGeometry* shell) {
  manualFilter_ = !(hardwareTrilinear_ && volume.hardwareFilter());
  pieces_ = volume.pieceCount() > 1;
  VkDescriptorBufferInfo ub{uniforms_.handle(), 0, sizeof(ClassicalUniforms)};
  const auto img = volumePieceInfos(volume);
  const VkDescriptorBufferInfo bricks = volume.brickRanges(), table = volume.preintegration();
  std::array<VkWriteDescriptorSet, 5> w{};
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
  writeVolumeExtras(w[2], w[3], bricks, table);
  VkDescriptorBufferInfo sb{};
  if (shell) sb = {shell->faceNormals(), 0, shell->faceNormalsBytes()};
  w[4].dstBinding = 2;
  w[4].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  w[4].pBufferInfo = &sb;
  vkUpdateDescriptorSets(device_.handle(), shell ? 5u : 4u, w.data(), 0, nullptr);
}

void ClassicalPass::setUniforms(const ClassicalUniforms& u) {
  std::memcpy(uniforms_.mapped(), &u, sizeof(u));
  drawSurface_ = u.mode.w != 0;
}

Result<void> ClassicalPass::ensureFramebuffer(const OffscreenTarget& target) {
  if (framebuffer_ && framebufferTarget_ == target.colorView() && width_ == target.width() &&
      height_ == target.height())
    return {};
  framebuffer_.reset();
  const VkExtent3D extent{std::uint32_t(target.width()), std::uint32_t(target.height()), 1};
  VkImageCreateInfo info =
      imageInfo(VK_IMAGE_TYPE_2D, kHitFormat, extent,
                VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_INPUT_ATTACHMENT_BIT);
  hit_ = GpuImage();
  auto hit = GpuImage::create(device_, allocator_, info, VK_IMAGE_VIEW_TYPE_2D, "classical hit");
  if (!hit) return hit.error();
  hit_ = std::move(*hit);
  info = imageInfo(VK_IMAGE_TYPE_2D, kDepthFormat, extent,
                   VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);
  depth_ = GpuImage();
  auto depth =
      GpuImage::create(device_, allocator_, info, VK_IMAGE_VIEW_TYPE_2D, "classical depth");
  if (!depth) return depth.error();
  depth_ = std::move(*depth);

  std::array<VkImageView, 3> views{target.colorView(), hit_.view(), depth_.view()};
  VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fb.renderPass = renderPass_.get();
  fb.attachmentCount = std::uint32_t(views.size());
  fb.pAttachments = views.data();
  fb.width = std::uint32_t(target.width());
  fb.height = std::uint32_t(target.height());
  fb.layers = 1;
  VkFramebuffer raw = VK_NULL_HANDLE;
  CHECK_VK(vkCreateFramebuffer(device_.handle(), &fb, nullptr, &raw));
  framebuffer_ = DeviceHandle<VkFramebuffer>(device_.handle(), raw, vkDestroyFramebuffer);
  device_.setName(raw, VK_OBJECT_TYPE_FRAMEBUFFER, "classical framebuffer");
  framebufferTarget_ = target.colorView();
  width_ = target.width();
  height_ = target.height();

  // The input attachment descriptor follows the hit image.
  VkDescriptorImageInfo in{VK_NULL_HANDLE, hit_.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = set_;
  w.dstBinding = 3;
  w.descriptorCount = 1;
  w.descriptorType = VK_DESCRIPTOR_TYPE_INPUT_ATTACHMENT;
  w.pImageInfo = &in;
  vkUpdateDescriptorSets(device_.handle(), 1, &w, 0, nullptr);
  return {};
}

Result<void> ClassicalPass::record(VkCommandBuffer cmd, const OffscreenTarget& target,
                                   const ShellGeometry* shell) {
  TV_TRY(ensureFramebuffer(target));
  if (!surfacePipeline_)
    surfacePipeline_ =
        DeviceHandle<VkPipeline>(device_.handle(), makePipeline(true, false), vkDestroyPipeline);
  VkPipeline volume = volumePipeline(manualFilter_);
  if (queries_) {
    vkCmdResetQueryPool(cmd, queries_.get(), 0, 2);
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_.get(), 0);
  }
  std::array<VkClearValue, 3> clear{};
  clear[0].color = {{0.0f, 0.0f, 0.0f, 0.0f}};   // background: black, alpha 0 (spec §3)
  clear[1].color = {{-1.0f, 0.0f, 0.0f, 0.0f}};  // t < 0: no M_curv hit
  clear[2].depthStencil = {1.0f, 0};
  VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  begin.renderPass = renderPass_.get();
  begin.framebuffer = framebuffer_.get();
  begin.renderArea = {{0, 0}, {std::uint32_t(target.width()), std::uint32_t(target.height())}};
  begin.clearValueCount = std::uint32_t(clear.size());
  begin.pClearValues = clear.data();
  vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
  VkViewport viewport{0.0f, 0.0f, float(target.width()), float(target.height()), 0.0f, 1.0f};
  VkRect2D scissor = begin.renderArea;
  if (shell && drawSurface_) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, surfacePipeline_.get());
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelineLayout_.get(), 0, 1,
                            &set_, 0, nullptr);
    VkBuffer vb = shell->vertices();
    VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &offset);
    vkCmdBindIndexBuffer(cmd, shell->indices(), 0, VK_INDEX_TYPE_UINT32);
    // One draw of every face from index 0, so gl_PrimitiveID is the face index.
    vkCmdDrawIndexed(cmd, shell->indexCount(), 1, 0, 0, 0);
  }
  vkCmdNextSubpass(cmd, VK_SUBPASS_CONTENTS_INLINE);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, volume);
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &scissor);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelineLayout_.get(), 0, 1, &set_,
                          0, nullptr);
  vkCmdDraw(cmd, 3, 1, 0, 0);
  vkCmdEndRenderPass(cmd);
  if (queries_) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_.get(), 1);
  return {};
}

double ClassicalPass::lastGpuMs() const {
  if (!queries_) return -1.0;
  std::array<std::uint64_t, 2> ts{};
  VkResult r = vkGetQueryPoolResults(device_.handle(), queries_.get(), 0, 2, sizeof(ts), ts.data(),
                                     sizeof(std::uint64_t), VK_QUERY_RESULT_64_BIT);
  if (r != VK_SUCCESS) return -1.0;
  const std::uint32_t bits = device_.timestampValidBits();
  const std::uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
  const std::uint64_t ticks = ((ts[1] & mask) - (ts[0] & mask)) & mask;
  return double(ticks) * double(device_.properties().limits.timestampPeriod) * 1e-6;
}

}  // namespace thinvol::gpu
