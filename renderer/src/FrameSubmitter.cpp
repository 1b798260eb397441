#include "FrameSubmitter.hpp"

#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

FrameSubmitter::FrameSubmitter(const Device& device) : device_(device) {
  const VkDevice d = device.handle();
  VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  poolInfo.queueFamilyIndex = device.queueFamily();
  VkCommandPool pool = VK_NULL_HANDLE;
  CHECK_VK(vkCreateCommandPool(d, &poolInfo, nullptr, &pool));
  pool_ = DeviceHandle<VkCommandPool>(d, pool, vkDestroyCommandPool);
  device.setName(pool, VK_OBJECT_TYPE_COMMAND_POOL, "frame command pool");
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = pool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  CHECK_VK(vkAllocateCommandBuffers(d, &alloc, &cmd_));
  device.setName(cmd_, VK_OBJECT_TYPE_COMMAND_BUFFER, "frame commands");
  VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  CHECK_VK(vkCreateFence(d, &fenceInfo, nullptr, &fence));
  fence_ = DeviceHandle<VkFence>(d, fence, vkDestroyFence);
  device.setName(fence, VK_OBJECT_TYPE_FENCE, "frame fence");
}

FrameSubmitter::~FrameSubmitter() = default;  // every submission was waited for

void FrameSubmitter::submit(const char* name, const FrameSync& sync,
                            const std::function<void(VkCommandBuffer)>& record) {
  CHECK(sync.waitStages.size() == sync.waitSemaphores.size());
  CHECK_VK(vkResetCommandBuffer(cmd_, 0));
  device_.setName(cmd_, VK_OBJECT_TYPE_COMMAND_BUFFER, name);
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  CHECK_VK(vkBeginCommandBuffer(cmd_, &begin));
  record(cmd_);
  CHECK_VK(vkEndCommandBuffer(cmd_));
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.waitSemaphoreCount = std::uint32_t(sync.waitSemaphores.size());
  submit.pWaitSemaphores = sync.waitSemaphores.data();
  submit.pWaitDstStageMask = sync.waitStages.data();
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd_;
  submit.signalSemaphoreCount = std::uint32_t(sync.signalSemaphores.size());
  submit.pSignalSemaphores = sync.signalSemaphores.data();
  VkFence fence = sync.fence ? sync.fence : fence_.get();
  if (!sync.fence) CHECK_VK(vkResetFences(device_.handle(), 1, &fence));
  CHECK_VK(vkQueueSubmit(device_.queue(), 1, &submit, fence));
  CHECK_VK(vkWaitForFences(device_.handle(), 1, &fence, VK_TRUE, UINT64_MAX));
}

}  // namespace thinvol::gpu
