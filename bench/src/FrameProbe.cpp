#include "FrameProbe.hpp"

#include <cstring>

#include "frame_probe.comp.h"
#include "renderer/VulkanCheck.hpp"

namespace thinvol::bench {

namespace {

// std430 layout of ProbeCase in frame_probe.comp: 12 vec4.
struct ProbeCaseGpu {
  glm::vec4 v[12];
};
static_assert(sizeof(ProbeCaseGpu) == 12 * 16);

struct Push {
  glm::vec2 tol;
  std::uint32_t count;
  std::uint32_t pad;
};

glm::vec4 f4(const glm::dvec3& v) {
  return glm::vec4(glm::vec3(v), 0.0f);
}

}  // namespace

FrameProbe::FrameProbe(const gpu::Device& device) : device_(device), allocator_(device) {
  const VkDevice d = device.handle();
  VkDescriptorSetLayoutBinding bindings[2] = {
      {0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
      {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr}};
  VkDescriptorSetLayoutCreateInfo sl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  sl.bindingCount = 2;
  sl.pBindings = bindings;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  CHECK_VK(vkCreateDescriptorSetLayout(d, &sl, nullptr, &setLayout));
  setLayout_ = {d, setLayout, vkDestroyDescriptorSetLayout};
  device.setName(setLayout, VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, "frame probe set layout");

  VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Push)};
  VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &setLayout;
  pl.pushConstantRangeCount = 1;
  pl.pPushConstantRanges = &range;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  CHECK_VK(vkCreatePipelineLayout(d, &pl, nullptr, &layout));
  pipelineLayout_ = {d, layout, vkDestroyPipelineLayout};
  device.setName(layout, VK_OBJECT_TYPE_PIPELINE_LAYOUT, "frame probe pipeline layout");

  VkShaderModuleCreateInfo sm{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  sm.codeSize = sizeof(frame_probe_comp_spv);
  sm.pCode = frame_probe_comp_spv;
  VkShaderModule module = VK_NULL_HANDLE;
  CHECK_VK(vkCreateShaderModule(d, &sm, nullptr, &module));
  gpu::DeviceHandle<VkShaderModule> moduleOwner(d, module, vkDestroyShaderModule);
  device.setName(module, VK_OBJECT_TYPE_SHADER_MODULE, "frame_probe.comp");

  VkComputePipelineCreateInfo cp{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  cp.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  cp.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  cp.stage.module = module;
  cp.stage.pName = "main";
  cp.layout = layout;
  VkPipeline pipeline = VK_NULL_HANDLE;
  CHECK_VK(vkCreateComputePipelines(d, VK_NULL_HANDLE, 1, &cp, nullptr, &pipeline));
  pipeline_ = {d, pipeline, vkDestroyPipeline};
  device.setName(pipeline, VK_OBJECT_TYPE_PIPELINE, "frame probe pipeline");

  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2};
  VkDescriptorPoolCreateInfo dp{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dp.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  dp.maxSets = 1;
  dp.poolSizeCount = 1;
  dp.pPoolSizes = &size;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  CHECK_VK(vkCreateDescriptorPool(d, &dp, nullptr, &pool));
  pool_ = {d, pool, vkDestroyDescriptorPool};
  device.setName(pool, VK_OBJECT_TYPE_DESCRIPTOR_POOL, "frame probe descriptor pool");
}

FrameProbe::~FrameProbe() = default;

Result<std::vector<glm::vec3>> FrameProbe::run(const std::vector<FrameProbeCase>& cases,
                                               const FrameTolerances& tol) {
  std::vector<glm::vec3> rays;
  if (cases.empty()) return rays;
  std::vector<ProbeCaseGpu> in(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const FrameProbeCase& c = cases[i];
    in[i] = {{f4(c.a.x), f4(c.a.y), f4(c.a.n), f4(c.b.x), f4(c.b.y), f4(c.b.n), f4(c.c.x),
              f4(c.c.y), f4(c.c.n), f4(c.bary), f4(c.faceNormal), f4(c.rbar)}};
  }
  const VkDeviceSize inBytes = in.size() * sizeof(ProbeCaseGpu);
  const VkDeviceSize outBytes = cases.size() * sizeof(glm::vec4);
  auto input = gpu::Buffer::create(device_, allocator_, inBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                   gpu::MemoryUsage::Upload, "frame probe cases");
  if (!input) return input.error();
  auto output =
      gpu::Buffer::create(device_, allocator_, outBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                          gpu::MemoryUsage::Readback, "frame probe rays");
  if (!output) return output.error();
  std::memcpy(input->mapped(), in.data(), inBytes);

  const VkDevice d = device_.handle();
  VkDescriptorSetLayout setLayout = setLayout_.get();
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = pool_.get();
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &setLayout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  CHECK_VK(vkAllocateDescriptorSets(d, &ai, &set));  // not named: Device::setName
  VkDescriptorBufferInfo bi[2] = {{input->handle(), 0, inBytes}, {output->handle(), 0, outBytes}};
  VkWriteDescriptorSet w[2] = {};
  for (int i = 0; i < 2; ++i) {
    w[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    w[i].dstSet = set;
    w[i].dstBinding = std::uint32_t(i);
    w[i].descriptorCount = 1;
    w[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w[i].pBufferInfo = &bi[i];
  }
  vkUpdateDescriptorSets(d, 2, w, 0, nullptr);

  Push push{glm::vec2(float(tol.zeroNormal), float(tol.parallelTangent)),
            std::uint32_t(cases.size()), 0};
  device_.submitOnce("frame probe", [&](VkCommandBuffer cmd) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_.get());
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelineLayout_.get(), 0, 1, &set,
                            0, nullptr);
    vkCmdPushConstants(cmd, pipelineLayout_.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Push),
                       &push);
    vkCmdDispatch(cmd, std::uint32_t((cases.size() + 63) / 64), 1, 1);
    // The host reads the rays after the submit's fence.
    VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0,
                         1, &b, 0, nullptr, 0, nullptr);
  });
  CHECK_VK(vkFreeDescriptorSets(d, pool_.get(), 1, &set));
  const auto* r = reinterpret_cast<const glm::vec4*>(output->mapped());
  rays.resize(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) rays[i] = glm::vec3(r[i]);
  return rays;
}

}  // namespace thinvol::bench
