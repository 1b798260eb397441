#include "ExternalTargetPass.hpp"

#include "PassSetup.hpp"
#include "renderer/VulkanCheck.hpp"
// SPIR-V compiled at build time from shaders/present.{vert,frag}.
#include "present.frag.h"
#include "present.vert.h"

namespace thinvol::gpu {

bool isSupportedExternalFormat(VkFormat format) {
  return format == VK_FORMAT_R8G8B8A8_UNORM || format == VK_FORMAT_R8G8B8A8_SRGB ||
         format == VK_FORMAT_B8G8R8A8_UNORM || format == VK_FORMAT_B8G8R8A8_SRGB;
}

namespace {

bool isSrgb(VkFormat format) {
  return format == VK_FORMAT_R8G8B8A8_SRGB || format == VK_FORMAT_B8G8R8A8_SRGB;
}

}  // namespace

ExternalTargetPass::ExternalTargetPass(const Device& device, MemoryAllocator& allocator)
    : device_(device), allocator_(allocator) {
  std::array<VkDescriptorSetLayoutBinding, 1> bindings{};
  bindings[0] = {0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                 nullptr};
  DescriptorSetup descriptors = singleDescriptorSet(device, bindings, "external target");
  setLayout_ = std::move(descriptors.setLayout);
  pipelineLayout_ = std::move(descriptors.pipelineLayout);
  pool_ = std::move(descriptors.pool);
  set_ = descriptors.set;
  vert_ = shaderModule(device, present_vert_spv, sizeof(present_vert_spv), "present.vert");
  frag_ = shaderModule(device, present_frag_spv, sizeof(present_frag_spv), "present.frag");
  // texelFetch only; the sampler is required by the descriptor type.
  sampler_ = nearestSampler(device, "external target sampler");
}

ExternalTargetPass::~ExternalTargetPass() = default;

const ExternalTargetPass::FormatPipeline& ExternalTargetPass::formatPipeline(VkFormat format) {
  auto it = formats_.find(format);
  if (it != formats_.end()) return it->second;
  FormatPipeline fp;
  // The layouts are changed by explicit barriers around the pass.
  VkAttachmentDescription color{};
  color.format = format;
  color.samples = VK_SAMPLE_COUNT_1_BIT;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;  // every pixel is written
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  color.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  color.finalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &ref;
  VkRenderPassCreateInfo rpi{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  rpi.attachmentCount = 1;
  rpi.pAttachments = &color;
  rpi.subpassCount = 1;
  rpi.pSubpasses = &subpass;
  VkRenderPass rp = VK_NULL_HANDLE;
  CHECK_VK(vkCreateRenderPass(device_.handle(), &rpi, nullptr, &rp));
  fp.renderPass = DeviceHandle<VkRenderPass>(device_.handle(), rp, vkDestroyRenderPass);
  device_.setName(rp, VK_OBJECT_TYPE_RENDER_PASS, "external target render pass");

  VkBool32 decode = isSrgb(format) ? VK_TRUE : VK_FALSE;
  VkSpecializationMapEntry entry{0, 0, sizeof(VkBool32)};
  VkSpecializationInfo spec{1, &entry, sizeof(decode), &decode};
  const std::array<VkPipelineShaderStageCreateInfo, 2> stages{
      shaderStage(VK_SHADER_STAGE_VERTEX_BIT, vert_.get()),
      shaderStage(VK_SHADER_STAGE_FRAGMENT_BIT, frag_.get(), &spec)};
  VkPipelineVertexInputStateCreateInfo vi{
      VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  const FixedPipelineState fixed;
  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  info.stageCount = std::uint32_t(stages.size());
  info.pStages = stages.data();
  info.pVertexInputState = &vi;
  fixed.apply(info);
  info.layout = pipelineLayout_.get();
  info.renderPass = rp;
  VkPipeline p = VK_NULL_HANDLE;
  CHECK_VK(vkCreateGraphicsPipelines(device_.handle(), VK_NULL_HANDLE, 1, &info, nullptr, &p));
  fp.pipeline = DeviceHandle<VkPipeline>(device_.handle(), p, vkDestroyPipeline);
  device_.setName(p, VK_OBJECT_TYPE_PIPELINE, "external target copy");
  return formats_.emplace(format, std::move(fp)).first->second;
}

void ExternalTargetPass::bindSource(const OffscreenTarget& source) {
  if (boundSource_ == source.serial()) return;
  VkDescriptorImageInfo img{sampler_.get(), source.arrayView(),
                            VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = set_;
  w.dstBinding = 0;
  w.descriptorCount = 1;
  w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  w.pImageInfo = &img;
  vkUpdateDescriptorSets(device_.handle(), 1, &w, 0, nullptr);
  boundSource_ = source.serial();
}

ExternalTargetPass::ViewCopy* ExternalTargetPass::viewCopy(std::size_t view,
                                                           const ExternalImage& like) {
  if (copies_.size() <= view) copies_.resize(view + 1);
  ViewCopy& c = copies_[view];
  const bool same = c.format == like.format && c.width == like.width && c.height == like.height;
  if (same && c.image.handle() != VK_NULL_HANDLE) return &c;
  if (same && c.failed) return nullptr;  // the output is drawn, as the first time
  c = ViewCopy{};
  c.format = like.format;
  c.width = like.width;
  c.height = like.height;
  VkImageCreateInfo info = imageInfo(
      VK_IMAGE_TYPE_2D, like.format, {std::uint32_t(like.width), std::uint32_t(like.height), 1},
      VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  auto image = GpuImage::create(device_, allocator_, info, VK_IMAGE_VIEW_TYPE_2D,
                                "external view copy " + std::to_string(view));
  if (!image) {  // out of memory: the output is drawn instead
    c.failed = true;
    return nullptr;
  }
  c.image = std::move(*image);
  VkImageView v = c.image.view();
  c.framebuffer =
      framebuffer(device_, formatPipeline(like.format).renderPass.get(), {&v, 1}, like.width,
                  like.height, "external view copy framebuffer " + std::to_string(view));
  return &c;
}

void ExternalTargetPass::record(VkCommandBuffer cmd, const OffscreenTarget& source,
                                std::span<const ExternalImage> outputs, bool reused) {
  // Our 8-bit copies hold the target's image only until the next render.
  if (!reused || copiesSource_ != source.serial()) {
    for (ViewCopy& c : copies_) c.current = false;
    copiesSource_ = source.serial();
  }
  if (outputs.empty()) return;

  // A draw of source layer `view` into a framebuffer: the outputs written
  // directly, and the copies a reused frame needs that do not hold it yet.
  struct Draw {
    std::size_t view;
    VkFramebuffer framebuffer;
    VkFormat format;
    int width, height;
  };
  std::vector<Draw> draws;
  std::vector<std::size_t> copied;  // outputs copied from copies_[i]
  // One barrier before the draws, one before the copies, one after (each is
  // a flush on lavapipe). Before: the source from the passes' writes (or an
  // earlier readback) to sampling; the outputs from the caller's layout to
  // colour attachment or transfer destination, the stage chaining with a
  // window's acquire semaphore waited on at COLOR_ATTACHMENT_OUTPUT.
  std::vector<VkImageMemoryBarrier> before, toCopy, after;
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const ExternalImage& o = outputs[i];
    ViewCopy* copy = reused && o.transferDst ? viewCopy(i, o) : nullptr;
    if (copy) {
      ViewCopy& c = *copy;
      if (!c.current) {
        draws.push_back({i, c.framebuffer.get(), o.format, o.width, o.height});
        before.push_back(layerBarrier(c.image.handle(), 0, VK_IMAGE_LAYOUT_UNDEFINED,
                                      VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, 0,
                                      VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT));
        toCopy.push_back(layerBarrier(c.image.handle(), 0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                      VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                                      VK_ACCESS_TRANSFER_READ_BIT));
        c.current = true;  // once this submission ran (the renderer waits for it)
      }
      copied.push_back(i);
      before.push_back(layerBarrier(o.image, o.layer, o.oldLayout,
                                    VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                                    VK_ACCESS_TRANSFER_WRITE_BIT));
      after.push_back(layerBarrier(o.image, o.layer, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                   o.finalLayout, VK_ACCESS_TRANSFER_WRITE_BIT,
                                   VK_ACCESS_MEMORY_READ_BIT));
      continue;
    }
    const FormatPipeline& fp = formatPipeline(o.format);
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = o.image;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = o.format;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, o.layer, 1};
    // Per submission: creating and destroying them costs ~1 µs on lavapipe
    // (~10 µs with validation), not worth a cache keyed on the caller's
    // handles, which a window's resize may hand out again for new images.
    VkImageView view = VK_NULL_HANDLE;
    CHECK_VK(vkCreateImageView(device_.handle(), &vi, nullptr, &view));
    frameViews_.emplace_back(device_.handle(), view, vkDestroyImageView);
    device_.setName(view, VK_OBJECT_TYPE_IMAGE_VIEW, "external image view " + std::to_string(i));
    frameFramebuffers_.push_back(framebuffer(device_, fp.renderPass.get(), {&view, 1}, o.width,
                                             o.height,
                                             "external framebuffer " + std::to_string(i)));
    draws.push_back({i, frameFramebuffers_.back().get(), o.format, o.width, o.height});
    before.push_back(layerBarrier(o.image, o.layer, o.oldLayout,
                                  VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, 0,
                                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT));
    after.push_back(layerBarrier(o.image, o.layer, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                 o.finalLayout, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                                 VK_ACCESS_MEMORY_READ_BIT));
  }
  if (!draws.empty()) {
    bindSource(source);
    before.push_back(layerBarrier(source.image(), 0, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                  VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                                  std::uint32_t(source.layers())));
    after.push_back(layerBarrier(source.image(), 0, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                                 VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, 0,
                                 VK_ACCESS_TRANSFER_READ_BIT, std::uint32_t(source.layers())));
  }
  vkCmdPipelineBarrier(
      cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
      VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
          VK_PIPELINE_STAGE_TRANSFER_BIT,
      0, 0, nullptr, 0, nullptr, std::uint32_t(before.size()), before.data());

  for (const Draw& d : draws) {
    const FormatPipeline& fp = formatPipeline(d.format);
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = fp.renderPass.get();
    begin.framebuffer = d.framebuffer;
    begin.renderArea = {{0, 0}, {std::uint32_t(d.width), std::uint32_t(d.height)}};
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, fp.pipeline.get());
    VkViewport viewport{0.0f, 0.0f, float(d.width), float(d.height), 0.0f, 1.0f};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &begin.renderArea);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelineLayout_.get(), 0, 1,
                            &set_, 0, nullptr);
    pushFirstView(cmd, pipelineLayout_.get(), std::int32_t(d.view));
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRenderPass(cmd);
  }

  if (!copied.empty()) {
    if (!toCopy.empty())
      vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                           VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr,
                           std::uint32_t(toCopy.size()), toCopy.data());
    for (std::size_t i : copied) {
      const ExternalImage& o = outputs[i];
      VkImageCopy region{};
      region.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, o.layer, 1};
      region.extent = {std::uint32_t(o.width), std::uint32_t(o.height), 1};
      vkCmdCopyImage(cmd, copies_[i].image.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, o.image,
                     VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    }
  }

  // After: the outputs to the caller's final layout (whatever reads them
  // next: a present, the runtime's compositor, a copy), the source back to
  // TRANSFER_SRC for a readback or the next frame's passes.
  vkCmdPipelineBarrier(cmd,
                       VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                           VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0, nullptr,
                       std::uint32_t(after.size()), after.data());
}

void ExternalTargetPass::releaseFrameObjects() {
  frameFramebuffers_.clear();
  frameViews_.clear();
}

}  // namespace thinvol::gpu
