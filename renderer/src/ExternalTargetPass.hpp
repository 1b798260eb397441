// Writes the views of the renderer's RGBA32F target into external images
// (renderer/ExternalTarget.hpp): per view one render pass over the external
// image's layer with a full-screen triangle (shaders/present.frag), with the
// layout transitions from the caller's oldLayout to its finalLayout. A
// render pass and pipeline per external format, built on first use; the
// external images' views and framebuffers live for one submission.
#pragma once

#include <map>
#include <span>
#include <vector>

#include "renderer/ExternalTarget.hpp"
#include "renderer/OffscreenTarget.hpp"

namespace thinvol::gpu {

class ExternalTargetPass {
 public:
  explicit ExternalTargetPass(const Device& device);
  ~ExternalTargetPass();
  ExternalTargetPass(const ExternalTargetPass&) = delete;
  ExternalTargetPass& operator=(const ExternalTargetPass&) = delete;

  // Records outputs[i] <- layer i of source. The source is in
  // TRANSFER_SRC_OPTIMAL (as the passes leave it) and is left so.
  void record(VkCommandBuffer cmd, const OffscreenTarget& source,
              std::span<const ExternalImage> outputs);
  // After the submission that record() went into finished.
  void releaseFrameObjects();

 private:
  struct FormatPipeline {
    DeviceHandle<VkRenderPass> renderPass;
    DeviceHandle<VkPipeline> pipeline;
  };
  const Device& device_;
  DeviceHandle<VkDescriptorSetLayout> setLayout_;
  DeviceHandle<VkPipelineLayout> pipelineLayout_;
  DeviceHandle<VkDescriptorPool> pool_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  DeviceHandle<VkSampler> sampler_;
  DeviceHandle<VkShaderModule> vert_, frag_;
  std::map<VkFormat, FormatPipeline> formats_;
  std::uint64_t boundSource_ = 0;
  std::vector<DeviceHandle<VkImageView>> frameViews_;
  std::vector<DeviceHandle<VkFramebuffer>> frameFramebuffers_;

  const FormatPipeline& formatPipeline(VkFormat format);
};

}  // namespace thinvol::gpu
