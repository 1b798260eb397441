// Writes the views of the renderer's RGBA32F target into external images
// (renderer/ExternalTarget.hpp): per view one render pass over the external
// image's layer with a full-screen triangle (shaders/present.frag), with the
// layout transitions from the caller's oldLayout to its finalLayout. A
// render pass and pipeline per external format, built on first use; the
// external images' views and framebuffers live for one submission. A reused
// frame goes into an output with transferDst as a copy of our own 8-bit
// copy of the view (drawn by the first reused frame that needs it).
#pragma once

#include <map>
#include <span>
#include <vector>

#include "renderer/ExternalTarget.hpp"
#include "renderer/GpuImage.hpp"
#include "renderer/MemoryAllocator.hpp"
#include "renderer/OffscreenTarget.hpp"

namespace thinvol::gpu {

class ExternalTargetPass {
 public:
  // allocator: the renderer's (the view copies'), outliving this pass.
  ExternalTargetPass(const Device& device, MemoryAllocator& allocator);
  ~ExternalTargetPass();
  ExternalTargetPass(const ExternalTargetPass&) = delete;
  ExternalTargetPass& operator=(const ExternalTargetPass&) = delete;

  // Records outputs[i] <- layer i of source. The source is in
  // TRANSFER_SRC_OPTIMAL (as the passes leave it) and is left so. reused:
  // the source holds the same image as at the last call (nothing was
  // rendered since); called for every frame, with or without outputs.
  void record(VkCommandBuffer cmd, const OffscreenTarget& source,
              std::span<const ExternalImage> outputs, bool reused);
  // After the submission that record() went into finished.
  void releaseFrameObjects();

 private:
  struct FormatPipeline {
    DeviceHandle<VkRenderPass> renderPass;
    DeviceHandle<VkPipeline> pipeline;
  };
  // The 8-bit copy of one view in an output's format (the same bytes the
  // pass writes there), for reused frames.
  struct ViewCopy {
    GpuImage image;
    DeviceHandle<VkFramebuffer> framebuffer;
    VkFormat format = VK_FORMAT_UNDEFINED;
    int width = 0, height = 0;
    bool current = false;  // holds the source's image
    bool failed = false;   // could not be allocated at this format and size: not retried
  };
  const Device& device_;
  MemoryAllocator& allocator_;  // the view copies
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
  std::vector<ViewCopy> copies_;  // per view
  std::uint64_t copiesSource_ = 0;

  const FormatPipeline& formatPipeline(VkFormat format);
  void bindSource(const OffscreenTarget& source);
  // The copy of view `view` in like's format and size (made on first use);
  // null when it cannot be allocated.
  ViewCopy* viewCopy(std::size_t view, const ExternalImage& like);
};

}  // namespace thinvol::gpu
