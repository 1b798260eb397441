#include "PassSetup.hpp"

#include <vector>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

DeviceHandle<VkShaderModule> shaderModule(const Device& device, const std::uint32_t* code,
                                          std::size_t bytes, const char* name) {
  VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  info.codeSize = bytes;
  info.pCode = code;
  VkShaderModule m = VK_NULL_HANDLE;
  CHECK_VK(vkCreateShaderModule(device.handle(), &info, nullptr, &m));
  device.setName(m, VK_OBJECT_TYPE_SHADER_MODULE, name);
  return DeviceHandle<VkShaderModule>(device.handle(), m, vkDestroyShaderModule);
}

DescriptorSetup singleDescriptorSet(const Device& device,
                                    std::span<const VkDescriptorSetLayoutBinding> bindings,
                                    const std::string& name) {
  const VkDevice d = device.handle();
  DescriptorSetup s;
  VkDescriptorSetLayoutCreateInfo sl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  sl.bindingCount = std::uint32_t(bindings.size());
  sl.pBindings = bindings.data();
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  CHECK_VK(vkCreateDescriptorSetLayout(d, &sl, nullptr, &setLayout));
  s.setLayout = DeviceHandle<VkDescriptorSetLayout>(d, setLayout, vkDestroyDescriptorSetLayout);
  device.setName(setLayout, VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, (name + " set layout").c_str());

  VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &setLayout;
  VkPushConstantRange push{kViewSelectStages, 0, sizeof(std::int32_t)};
  pl.pushConstantRangeCount = 1;
  pl.pPushConstantRanges = &push;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  CHECK_VK(vkCreatePipelineLayout(d, &pl, nullptr, &layout));
  s.pipelineLayout = DeviceHandle<VkPipelineLayout>(d, layout, vkDestroyPipelineLayout);
  device.setName(layout, VK_OBJECT_TYPE_PIPELINE_LAYOUT, (name + " pipeline layout").c_str());

  std::vector<VkDescriptorPoolSize> sizes;
  for (const VkDescriptorSetLayoutBinding& b : bindings)
    sizes.push_back({b.descriptorType, b.descriptorCount});
  VkDescriptorPoolCreateInfo dp{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dp.maxSets = 1;
  dp.poolSizeCount = std::uint32_t(sizes.size());
  dp.pPoolSizes = sizes.data();
  VkDescriptorPool pool = VK_NULL_HANDLE;
  CHECK_VK(vkCreateDescriptorPool(d, &dp, nullptr, &pool));
  s.pool = DeviceHandle<VkDescriptorPool>(d, pool, vkDestroyDescriptorPool);
  device.setName(pool, VK_OBJECT_TYPE_DESCRIPTOR_POOL, (name + " descriptor pool").c_str());

  VkDescriptorSetAllocateInfo ds{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ds.descriptorPool = pool;
  ds.descriptorSetCount = 1;
  ds.pSetLayouts = &setLayout;
  // Not named (Device::setName): its pool's name stands for it.
  CHECK_VK(vkAllocateDescriptorSets(d, &ds, &s.set));
  return s;
}

void pushFirstView(VkCommandBuffer cmd, VkPipelineLayout layout, std::int32_t firstView) {
  vkCmdPushConstants(cmd, layout, kViewSelectStages, 0, sizeof(firstView), &firstView);
}

void MultiviewInfo::apply(VkRenderPassCreateInfo& create, std::uint32_t viewMask,
                          std::uint32_t subpasses) {
  if (viewMask == 0) return;
  CHECK(subpasses <= masks.size());
  for (std::uint32_t i = 0; i < subpasses; ++i) masks[i] = viewMask;
  info.subpassCount = subpasses;
  info.pViewMasks = masks.data();
  // The views see nearly the same thing: a hint that they may be rendered together.
  info.correlationMaskCount = 1;
  info.pCorrelationMasks = &masks[0];
  info.pNext = create.pNext;
  create.pNext = &info;
}

VkPipelineShaderStageCreateInfo shaderStage(VkShaderStageFlagBits stage, VkShaderModule module,
                                            const VkSpecializationInfo* spec) {
  VkPipelineShaderStageCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  info.stage = stage;
  info.module = module;
  info.pName = "main";
  info.pSpecializationInfo = spec;
  return info;
}

DeviceHandle<VkSampler> nearestSampler(const Device& device, const std::string& name) {
  VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  si.magFilter = si.minFilter = VK_FILTER_NEAREST;
  si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  VkSampler sampler = VK_NULL_HANDLE;
  CHECK_VK(vkCreateSampler(device.handle(), &si, nullptr, &sampler));
  device.setName(sampler, VK_OBJECT_TYPE_SAMPLER, name.c_str());
  return DeviceHandle<VkSampler>(device.handle(), sampler, vkDestroySampler);
}

DeviceHandle<VkFramebuffer> framebuffer(const Device& device, VkRenderPass renderPass,
                                        std::span<const VkImageView> views, int width, int height,
                                        const std::string& name) {
  VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fb.renderPass = renderPass;
  fb.attachmentCount = std::uint32_t(views.size());
  fb.pAttachments = views.data();
  fb.width = std::uint32_t(width);
  fb.height = std::uint32_t(height);
  fb.layers = 1;  // also under multiview, where the views are the attachments' layers
  VkFramebuffer raw = VK_NULL_HANDLE;
  CHECK_VK(vkCreateFramebuffer(device.handle(), &fb, nullptr, &raw));
  device.setName(raw, VK_OBJECT_TYPE_FRAMEBUFFER, name);
  return DeviceHandle<VkFramebuffer>(device.handle(), raw, vkDestroyFramebuffer);
}

DeviceHandle<VkRenderPass> colorRenderPass(const Device& device, std::uint32_t viewMask,
                                           VkAttachmentLoadOp loadOp, const std::string& name) {
  VkAttachmentDescription color{};
  color.format = OffscreenTarget::kFormat;
  color.samples = VK_SAMPLE_COUNT_1_BIT;
  color.loadOp = loadOp;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  color.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  color.finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;  // ready for the readback copy
  VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &ref;
  std::array<VkSubpassDependency, 2> deps{};
  // Earlier uses of the image (a previous frame's readback, copy or
  // conversion into an external image) before this write...
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[0].srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  // ...and this write before the readback copy.
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  info.attachmentCount = 1;
  info.pAttachments = &color;
  info.subpassCount = 1;
  info.pSubpasses = &subpass;
  info.dependencyCount = std::uint32_t(deps.size());
  info.pDependencies = deps.data();
  MultiviewInfo multiview;
  multiview.apply(info, viewMask, 1);
  VkRenderPass rp = VK_NULL_HANDLE;
  CHECK_VK(vkCreateRenderPass(device.handle(), &info, nullptr, &rp));
  device.setName(rp, VK_OBJECT_TYPE_RENDER_PASS, viewMask ? name + " (multiview)" : name);
  return DeviceHandle<VkRenderPass>(device.handle(), rp, vkDestroyRenderPass);
}

VkFramebuffer TargetFramebuffers::get(const Device& device, VkRenderPass renderPass,
                                      const OffscreenTarget& target, int slot, bool multiview,
                                      const std::string& name) {
  if (target_ != target.serial()) {
    for (auto& f : framebuffers_) f.reset();
    target_ = target.serial();
  }
  DeviceHandle<VkFramebuffer>& f = framebuffers_[std::size_t(slot)];
  if (!f) {
    VkImageView view = multiview ? target.arrayView() : target.layerView(slot);
    f = framebuffer(device, renderPass, {&view, 1}, target.width(), target.height(),
                    multiview ? name + " framebuffer (multiview)"
                              : name + " framebuffer (layer " + std::to_string(slot) + ")");
  }
  return f.get();
}

VkImageMemoryBarrier layerBarrier(VkImage image, std::uint32_t layer, VkImageLayout from,
                                  VkImageLayout to, VkAccessFlags srcAccess,
                                  VkAccessFlags dstAccess, std::uint32_t layerCount) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = srcAccess;
  b.dstAccessMask = dstAccess;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, layer, layerCount};
  return b;
}

DeviceHandle<VkQueryPool> timestampQueries(const Device& device, const std::string& name) {
  if (device.timestampValidBits() == 0) return {};
  VkQueryPoolCreateInfo q{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  q.queryType = VK_QUERY_TYPE_TIMESTAMP;
  q.queryCount = 2;
  VkQueryPool qp = VK_NULL_HANDLE;
  CHECK_VK(vkCreateQueryPool(device.handle(), &q, nullptr, &qp));
  device.setName(qp, VK_OBJECT_TYPE_QUERY_POOL, (name + " timestamps").c_str());
  return DeviceHandle<VkQueryPool>(device.handle(), qp, vkDestroyQueryPool);
}

FixedPipelineState::FixedPipelineState() {
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  vp.viewportCount = 1;
  vp.scissorCount = 1;
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1.0f;
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                         VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  cb.attachmentCount = 1;
  cb.pAttachments = &blend;
  dy.dynamicStateCount = std::uint32_t(dyn.size());
  dy.pDynamicStates = dyn.data();
}

void FixedPipelineState::apply(VkGraphicsPipelineCreateInfo& info) const {
  info.pInputAssemblyState = &ia;
  info.pViewportState = &vp;
  info.pRasterizationState = &rs;
  info.pMultisampleState = &ms;
  info.pColorBlendState = &cb;
  info.pDynamicState = &dy;
}

}  // namespace thinvol::gpu
