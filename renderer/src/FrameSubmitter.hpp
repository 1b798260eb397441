// The renderer's frame submissions: one primary command buffer recorded and
// submitted with the caller's semaphores (a window's acquire / present) and
// fence, then waited for. Device::submitOnce is the same without them.
#pragma once

#include <functional>

#include "renderer/Device.hpp"
#include "renderer/ExternalTarget.hpp"

namespace thinvol::gpu {

class FrameSubmitter {
 public:
  explicit FrameSubmitter(const Device& device);
  ~FrameSubmitter();
  FrameSubmitter(const FrameSubmitter&) = delete;
  FrameSubmitter& operator=(const FrameSubmitter&) = delete;

  // Records, submits (waiting on / signalling sync's semaphores, signalling
  // sync.fence or our own) and waits for the submission to finish.
  void submit(const char* name, const FrameSync& sync,
              const std::function<void(VkCommandBuffer)>& record);

 private:
  const Device& device_;
  DeviceHandle<VkCommandPool> pool_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  DeviceHandle<VkFence> fence_;
};

}  // namespace thinvol::gpu
