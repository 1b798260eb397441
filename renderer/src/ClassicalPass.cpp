#include "renderer/ClassicalPass.hpp"

#include <cstdint>
#include <cstring>

#include "ClassicalUniforms.hpp"
#include "PassSetup.hpp"
#include "ViewUniforms.hpp"
#include "VolumeBindings.hpp"
#include "renderer/VulkanCheck.hpp"
// SPIR-V compiled at build time from shaders/classical*.{vert,frag}.
#include "classical.frag.h"
#include "classical.vert.h"
#include "classical_surface.frag.h"
#include "classical_surface.geom.h"
#include "classical_surface.vert.h"

namespace thinvol::gpu {

namespace {

constexpr VkFormat kHitFormat = VK_FORMAT_R32G32B32A32_SFLOAT;

// Attachments: 0 the target's colour, 1 the surface hit, 2 depth (of t).
// viewMask 0: one view per render pass; 0b11: multiview over two layers.
DeviceHandle<VkRenderPass> classicalRenderPass(const Device& device, std::uint32_t viewMask) {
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

  std::array<VkSubpassDependency, 4> deps{};
  // A previous frame's readback copy (or conversion into an external image)
  // before this frame's writes.
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 1;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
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
  // The previous view's uses of the hit and depth images (one render pass
  // per view reuses them) before this one clears them.
  deps[3].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[3].dstSubpass = 0;
  deps[3].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                         VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT |
                         VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  deps[3].dstStageMask =
      VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT;
  deps[3].srcAccessMask =
      VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  deps[3].dstAccessMask =
      VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;

  VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  info.attachmentCount = std::uint32_t(a.size());
  info.pAttachments = a.data();
  info.subpassCount = std::uint32_t(sp.size());
  info.pSubpasses = sp.data();
  info.dependencyCount = std::uint32_t(deps.size());
  info.pDependencies = deps.data();
  MultiviewInfo multiview;
  multiview.apply(info, viewMask, 2);
  VkRenderPass rp = VK_NULL_HANDLE;
  CHECK_VK(vkCreateRenderPass(device.handle(), &info, nullptr, &rp));
  device.setName(
      rp, VK_OBJECT_TYPE_RENDER_PASS,
      viewMask ? "classical pass render pass (multiview)" : "classical pass render pass");
  return DeviceHandle<VkRenderPass>(device.handle(), rp, vkDestroyRenderPass);
}

}  // namespace

ClassicalPass::ClassicalPass(const Device& device, MemoryAllocator& allocator)
    : device_(device), allocator_(allocator) {
  VkFormatProperties fp;
  vkGetPhysicalDeviceFormatProperties(device.physical(), kDepthFormat, &fp);
  CHECK_MSG(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT,
            "D32_SFLOAT depth attachments are required");
  // Multiview with the geometry stage needs multiviewGeometryShader, which
  // Device enables where supported; without it stereo takes a pass per eye.
  VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
  VkPhysicalDeviceFeatures2 f{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  f.pNext = &f11;
  vkGetPhysicalDeviceFeatures2(device.physical(), &f);
  multiviewGeometry_ = f11.multiviewGeometryShader == VK_TRUE;
  renderPasses_[0] = classicalRenderPass(device, 0);
  renderPasses_[1] = classicalRenderPass(device, 0b11);

  // Set 0: uniforms, volume, curved face normals (by gl_PrimitiveID), the
  // hit, the views (views.glsl); 8-11: the brick ranges, the
  // pre-integration table, the page table and feedback (VolumeBindings.hpp).
  std::array<VkDescriptorSetLayoutBinding, 9> bindings{};
  bindings[0] = {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
                 VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[1] = {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VolumeBinding::kMaxPieces,
                 VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[2] = {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[3] = {3, VK_DESCRIPTOR_TYPE_INPUT_ATTACHMENT, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
  bindings[4] = {4, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, kViewSelectStages, nullptr};
  bindings[5] = volumeExtrasBinding(8);
  bindings[6] = volumeExtrasBinding(9);
  bindings[7] = volumeExtrasBinding(10);
  bindings[8] = volumeExtrasBinding(11);
  DescriptorSetup descriptors = singleDescriptorSet(device, bindings, "classical pass");
  setLayout_ = std::move(descriptors.setLayout);
  pipelineLayout_ = std::move(descriptors.pipelineLayout);
  pool_ = std::move(descriptors.pool);
  set_ = descriptors.set;

  surfaceVert_ = shaderModule(device, classical_surface_vert_spv,
                              sizeof(classical_surface_vert_spv), "classical_surface.vert");
  surfaceGeom_ = shaderModule(device, classical_surface_geom_spv,
                              sizeof(classical_surface_geom_spv), "classical_surface.geom");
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
  views_ =
      Buffer::create(device, allocator, sizeof(ViewsUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                     MemoryUsage::Upload, "classical pass views")
          .value();
}

ClassicalPass::~ClassicalPass() = default;

VkPipeline ClassicalPass::makePipeline(bool surface, bool manualFilter, bool multiview) {
  // Specialisation constants 0-2 of volume_sampling.glsl (VolumeBindings.hpp).
  VolumeSpecialization specialization(manualFilter, pieces_, paged_);
  const VkSpecializationInfo& spec = specialization.info;
  const std::array<VkPipelineShaderStageCreateInfo, 3> stages{
      shaderStage(VK_SHADER_STAGE_VERTEX_BIT, surface ? surfaceVert_.get() : volumeVert_.get()),
      shaderStage(VK_SHADER_STAGE_FRAGMENT_BIT, surface ? surfaceFrag_.get() : volumeFrag_.get(),
                  surface ? nullptr : &spec),
      // The surface's geometry stage: each triangle's corners in pixels (wireframe).
      shaderStage(VK_SHADER_STAGE_GEOMETRY_BIT, surfaceGeom_.get())};

  // The surface reads the curved position of stream 0 and the overlay of
  // stream 1; the full-screen quad has no vertex input.
  std::array<VkVertexInputBindingDescription, 2> vb{{
      {0, sizeof(ShellVertex), VK_VERTEX_INPUT_RATE_VERTEX},
      {1, sizeof(ShellVertexParams), VK_VERTEX_INPUT_RATE_VERTEX},
  }};
  std::array<VkVertexInputAttributeDescription, 2> va{{
      {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(ShellVertex, curved)},
      {1, 1, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(ShellVertexParams, overlay)},
  }};
  VkPipelineVertexInputStateCreateInfo vi{
      VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  if (surface) {
    vi.vertexBindingDescriptionCount = std::uint32_t(vb.size());
    vi.pVertexBindingDescriptions = vb.data();
    vi.vertexAttributeDescriptionCount = std::uint32_t(va.size());
    vi.pVertexAttributeDescriptions = va.data();
  }
  const FixedPipelineState fixed;
  // Subpass 0 keeps the nearest t (gl_FragDepth = t / range).
  VkPipelineDepthStencilStateCreateInfo dss{
      VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  dss.depthTestEnable = VK_TRUE;
  dss.depthWriteEnable = VK_TRUE;
  dss.depthCompareOp = VK_COMPARE_OP_LESS;

  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  info.stageCount = surface ? 3u : 2u;
  info.pStages = stages.data();
  info.pVertexInputState = &vi;
  fixed.apply(info);
  info.pDepthStencilState = surface ? &dss : nullptr;
  info.layout = pipelineLayout_.get();
  info.renderPass = renderPasses_[multiview ? 1 : 0].get();
  info.subpass = surface ? 0 : 1;
  VkPipeline p = VK_NULL_HANDLE;
  CHECK_VK(vkCreateGraphicsPipelines(device_.handle(), VK_NULL_HANDLE, 1, &info, nullptr, &p));
  device_.setName(p, VK_OBJECT_TYPE_PIPELINE,
                  std::string(surface        ? "classical pass (M_curv hits"
                              : manualFilter ? "classical pass (shader trilinear"
                                             : "classical pass (hardware trilinear") +
                      (multiview ? ", multiview)" : ")"));
  return p;
}

VkPipeline ClassicalPass::surfacePipeline(bool multiview) {
  DeviceHandle<VkPipeline>& slot = surfacePipelines_[multiview ? 1 : 0];
  if (!slot)
    slot = DeviceHandle<VkPipeline>(device_.handle(), makePipeline(true, false, multiview),
                                    vkDestroyPipeline);
  return slot.get();
}

VkPipeline ClassicalPass::volumePipeline(bool manualFilter, bool multiview) {
  DeviceHandle<VkPipeline>& slot =
      volumePipelines_[multiview ? 1 : 0]
                      [std::size_t(volumeVariant(manualFilter, pieces_, paged_))];
  if (!slot)
    slot = DeviceHandle<VkPipeline>(device_.handle(), makePipeline(false, manualFilter, multiview),
                                    vkDestroyPipeline);
  return slot.get();
}

void ClassicalPass::bind(const VolumeBinding& volume, const ShellGeometry* shell) {
  manualFilter_ = !(hardwareTrilinear_ && volume.hardwareFilter);
  pieces_ = volume.pieces;
  paged_ = volume.paged;
  VkDescriptorBufferInfo ub{uniforms_.handle(), 0, sizeof(ClassicalUniforms)};
  const auto& img = volume.images;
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
  w[2].dstBinding = 4;
  w[2].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  w[2].pBufferInfo = &vb;
  writeVolumeExtras(std::span<VkWriteDescriptorSet, 4>(w.data() + 3, 4), volume);
  VkDescriptorBufferInfo sb{};
  if (shell) sb = {shell->faceNormals(), 0, shell->faceNormalsBytes()};
  w[7].dstBinding = 2;
  w[7].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  w[7].pBufferInfo = &sb;
  vkUpdateDescriptorSets(device_.handle(), shell ? 8u : 7u, w.data(), 0, nullptr);
}

void ClassicalPass::setUniforms(const ClassicalUniforms& u) {
  std::memcpy(uniforms_.mapped(), &u, sizeof(u));
  drawSurface_ = u.mode.w != 0;
}

void ClassicalPass::setViews(const ViewsUniforms& v) {
  std::memcpy(views_.mapped(), &v, sizeof(v));
}

Result<void> ClassicalPass::ensureFramebuffers(const OffscreenTarget& target, bool multiview) {
  if (framebuffers_[0] && framebufferTarget_ == target.serial() &&
      framebufferMultiview_ == multiview)
    return {};
  for (auto& f : framebuffers_) f.reset();
  framebufferTarget_ = 0;
  const VkExtent3D extent{std::uint32_t(target.width()), std::uint32_t(target.height()), 1};
  const std::uint32_t layers = multiview ? std::uint32_t(target.layers()) : 1u;
  const VkImageViewType viewType = multiview ? VK_IMAGE_VIEW_TYPE_2D_ARRAY : VK_IMAGE_VIEW_TYPE_2D;
  VkImageCreateInfo info =
      imageInfo(VK_IMAGE_TYPE_2D, kHitFormat, extent,
                VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_INPUT_ATTACHMENT_BIT);
  info.arrayLayers = layers;
  hit_ = GpuImage();
  auto hit = GpuImage::create(device_, allocator_, info, viewType, "classical hit");
  if (!hit) return hit.error();
  hit_ = std::move(*hit);
  info = imageInfo(VK_IMAGE_TYPE_2D, kDepthFormat, extent,
                   VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);
  info.arrayLayers = layers;
  depth_ = GpuImage();
  auto depth = GpuImage::create(device_, allocator_, info, viewType, "classical depth");
  if (!depth) return depth.error();
  depth_ = std::move(*depth);

  const int count = multiview ? 1 : target.layers();
  for (int i = 0; i < count; ++i) {
    std::array<VkImageView, 3> views{multiview ? target.arrayView() : target.layerView(i),
                                     hit_.view(), depth_.view()};
    framebuffers_[std::size_t(i)] = framebuffer(
        device_, renderPasses_[multiview ? 1 : 0].get(), views, target.width(), target.height(),
        multiview ? "classical framebuffer (multiview)"
                  : "classical framebuffer (layer " + std::to_string(i) + ")");
  }
  framebufferTarget_ = target.serial();
  framebufferMultiview_ = multiview;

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
                                   const ShellGeometry* shell, bool multiview,
                                   const VkRect2D* area) {
  multiview = multiview && target.layers() > 1 && multiviewGeometry_;
  TV_TRY(ensureFramebuffers(target, multiview));
  VkPipeline surface = surfacePipeline(multiview);
  VkPipeline volume = volumePipeline(manualFilter_, multiview);
  // Multiview: one render pass instance draws every layer (gl_ViewIndex);
  // else one per layer, the push constant naming its view.
  const int passes = multiview ? 1 : target.layers();
  for (int pass = 0; pass < passes; ++pass) {
    std::array<VkClearValue, 3> clear{};
    clear[0].color = {{0.0f, 0.0f, 0.0f, 0.0f}};   // background: black, alpha 0 (spec §3)
    clear[1].color = {{-1.0f, 0.0f, 0.0f, 0.0f}};  // t < 0: no M_curv hit
    clear[2].depthStencil = {1.0f, 0};
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = renderPasses_[multiview ? 1 : 0].get();
    begin.framebuffer = framebuffers_[std::size_t(pass)].get();
    begin.renderArea =
        area ? *area
             : VkRect2D{{0, 0}, {std::uint32_t(target.width()), std::uint32_t(target.height())}};
    begin.clearValueCount = std::uint32_t(clear.size());
    begin.pClearValues = clear.data();
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    VkViewport viewport{0.0f, 0.0f, float(target.width()), float(target.height()), 0.0f, 1.0f};
    VkRect2D scissor = begin.renderArea;
    if (shell && drawSurface_) {
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, surface);
      vkCmdSetViewport(cmd, 0, 1, &viewport);
      vkCmdSetScissor(cmd, 0, 1, &scissor);
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelineLayout_.get(), 0, 1,
                              &set_, 0, nullptr);
      pushFirstView(cmd, pipelineLayout_.get(), pass);
      std::array<VkBuffer, 2> vbs{shell->vertices(), shell->params()};
      std::array<VkDeviceSize, 2> offsets{0, 0};
      vkCmdBindVertexBuffers(cmd, 0, 2, vbs.data(), offsets.data());
      vkCmdBindIndexBuffer(cmd, shell->indices(), 0, VK_INDEX_TYPE_UINT32);
      // One draw of every face from index 0, so gl_PrimitiveID is the face index.
      vkCmdDrawIndexed(cmd, shell->indexCount(), 1, 0, 0, 0);
    }
    vkCmdNextSubpass(cmd, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, volume);
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelineLayout_.get(), 0, 1,
                            &set_, 0, nullptr);
    pushFirstView(cmd, pipelineLayout_.get(), pass);
    vkCmdDraw(cmd, 6, 1, 0, 0);  // the full-screen quad (classical.vert)
    vkCmdEndRenderPass(cmd);
  }
  return {};
}

}  // namespace thinvol::gpu
