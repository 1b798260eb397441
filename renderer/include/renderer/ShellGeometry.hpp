// The shell on the GPU: M_flat (the proxy geometry that is rasterised) with
// the per-vertex attributes of the thin pass (paper Sect. 5.1): the curved
// position, the vertex frame C_v = {x, y, n}, front/back and the overlay
// colour; plus the curved face normals (the fold fallback, read by
// gl_PrimitiveID). Positions are stored relative to the volume centre
// (curved) and to M_flat's box centre (flat), so that large physical
// coordinates keep float precision.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "renderer/Buffer.hpp"
#include "scene/Shell.hpp"

namespace thinvol::gpu {

// Stream 0: geometry and frame, changed by edits of M_curv.
struct ShellVertex {
  float flat[3];
  float curved[3];
  float x[3], y[3], n[3];
};
// Stream 1: per-vertex parameters, changed by thickness and overlay edits.
struct ShellVertexParams {
  float front, back, offset;
  float overlay[4];
};

class ShellGeometry {
 public:
  ShellGeometry() = default;
  static Result<ShellGeometry> create(const Device& device, MemoryAllocator& allocator,
                                      const Shell& shell, const glm::dvec3& curvedOrigin);
  ShellGeometry(ShellGeometry&&) noexcept = default;
  ShellGeometry& operator=(ShellGeometry&&) noexcept = default;
  ShellGeometry(const ShellGeometry&) = delete;
  ShellGeometry& operator=(const ShellGeometry&) = delete;

  // Re-uploads vertices [first, first + count) (both streams) and faces
  // [firstFace, firstFace + faceCount) (normals); the topology is fixed.
  Result<void> updateVertices(const Shell& shell, std::uint32_t first, std::uint32_t count);
  Result<void> updateFaces(const Shell& shell, std::uint32_t firstFace, std::uint32_t faceCount);

  VkBuffer vertices() const { return vertices_.handle(); }
  VkBuffer params() const { return params_.handle(); }
  VkBuffer indices() const { return indices_.handle(); }
  VkBuffer faceNormals() const { return faceNormals_.handle(); }
  VkDeviceSize faceNormalsBytes() const { return faceNormals_.size(); }
  std::uint32_t indexCount() const { return indexCount_; }
  glm::dvec3 flatOrigin() const { return flatOrigin_; }
  glm::dvec3 curvedOrigin() const { return curvedOrigin_; }

 private:
  const Device* device_ = nullptr;
  MemoryAllocator* allocator_ = nullptr;
  Buffer vertices_, params_, indices_, faceNormals_;
  std::uint32_t vertexCount_ = 0, indexCount_ = 0;
  glm::dvec3 flatOrigin_{0.0}, curvedOrigin_{0.0};
};

}  // namespace thinvol::gpu
