// Pieces every pass builds the same way: shader modules from the SPIR-V
// compiled into the binary, one descriptor set with its layout, pipeline
// layout and pool, and a pair of timestamp queries.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "renderer/Device.hpp"
#include "renderer/DeviceHandle.hpp"

namespace thinvol::gpu {

DeviceHandle<VkShaderModule> shaderModule(const Device& device, const std::uint32_t* code,
                                          std::size_t bytes, const char* name);

struct DescriptorSetup {
  DeviceHandle<VkDescriptorSetLayout> setLayout;
  DeviceHandle<VkPipelineLayout> pipelineLayout;
  DeviceHandle<VkDescriptorPool> pool;
  VkDescriptorSet set = VK_NULL_HANDLE;
};

// One descriptor set of the given bindings, a pipeline layout holding only
// it, and a pool sized for exactly that set; objects named "<name> ...".
DescriptorSetup singleDescriptorSet(const Device& device,
                                    std::span<const VkDescriptorSetLayoutBinding> bindings,
                                    const std::string& name);

// Two timestamp queries (start, end), or an empty handle when the queue has
// no timestamps.
DeviceHandle<VkQueryPool> timestampQueries(const Device& device, const std::string& name);

}  // namespace thinvol::gpu
