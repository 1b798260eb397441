// The thin pass's frame code (shaders/frames.glsl) in a compute shader: given
// vertex frames, barycentrics, the curved face normal and r̄, the float32
// transformed ray r = C_p r̄ as the GPU computes it, for the stress test's
// ray-direction error against the double reference.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "renderer/Buffer.hpp"
#include "renderer/Device.hpp"
#include "renderer/DeviceHandle.hpp"
#include "renderer/MemoryAllocator.hpp"
#include "scene/Frames.hpp"

namespace thinvol::bench {

struct FrameProbeCase {
  Frame a, b, c;  // vertex frames (uploaded as float, as ShellGeometry does)
  glm::dvec3 bary{1.0 / 3.0};
  glm::dvec3 faceNormal{0.0};
  glm::dvec3 rbar{0, 0, -1};
};

class FrameProbe {
 public:
  explicit FrameProbe(const gpu::Device& device);
  ~FrameProbe();
  FrameProbe(const FrameProbe&) = delete;
  FrameProbe& operator=(const FrameProbe&) = delete;

  // r = C_p r̄ per case, float32, computed on the device.
  Result<std::vector<glm::vec3>> run(const std::vector<FrameProbeCase>& cases,
                                     const FrameTolerances& tol);

 private:
  const gpu::Device& device_;
  gpu::MemoryAllocator allocator_;
  gpu::DeviceHandle<VkDescriptorSetLayout> setLayout_;
  gpu::DeviceHandle<VkPipelineLayout> pipelineLayout_;
  gpu::DeviceHandle<VkPipeline> pipeline_;
  gpu::DeviceHandle<VkDescriptorPool> pool_;
};

}  // namespace thinvol::bench
