#include "renderer/ShellGeometry.hpp"

#include <vector>

namespace thinvol::gpu {

namespace {

void put(float* dst, const glm::dvec3& v) {
  dst[0] = float(v.x);
  dst[1] = float(v.y);
  dst[2] = float(v.z);
}

}  // namespace

Result<ShellGeometry> ShellGeometry::create(const Device& device, MemoryAllocator& allocator,
                                            const Shell& shell, const glm::dvec3& curvedOrigin) {
  CHECK(shell.vertexCount() > 0 && !shell.mesh.faces.empty());
  CHECK(shell.frames.size() == shell.vertexCount() && shell.front.size() == shell.vertexCount() &&
        shell.back.size() == shell.vertexCount());
  ShellGeometry g;
  g.device_ = &device;
  g.allocator_ = &allocator;
  g.vertexCount_ = std::uint32_t(shell.vertexCount());
  g.indexCount_ = std::uint32_t(3 * shell.mesh.faces.size());
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  g.flatOrigin_ = 0.5 * (lo + hi);
  g.curvedOrigin_ = curvedOrigin;
  const VkBufferUsageFlags dst = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  auto make = [&](Buffer& b, VkDeviceSize size, VkBufferUsageFlags usage,
                  const char* name) -> Result<void> {
    auto r = Buffer::create(device, allocator, size, usage | dst, MemoryUsage::DeviceLocal, name);
    if (!r) return r.error();
    b = std::move(*r);
    return {};
  };
  TV_TRY(make(g.vertices_, sizeof(ShellVertex) * g.vertexCount_, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
              "shell vertices"));
  TV_TRY(make(g.params_, sizeof(ShellVertexParams) * g.vertexCount_,
              VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, "shell vertex params"));
  TV_TRY(make(g.indices_, sizeof(std::uint32_t) * g.indexCount_, VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
              "shell indices"));
  TV_TRY(make(g.faceNormals_, sizeof(glm::vec4) * shell.mesh.faces.size(),
              VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "shell face normals"));
  std::vector<std::uint32_t> idx;
  idx.reserve(g.indexCount_);
  for (const Face& f : shell.mesh.faces) idx.insert(idx.end(), f.begin(), f.end());
  TV_TRY(g.indices_.write(device, allocator, 0, idx.data(), idx.size() * sizeof(std::uint32_t)));
  TV_TRY(g.updateVertices(shell, 0, g.vertexCount_));
  TV_TRY(g.updateFaces(shell, 0, std::uint32_t(shell.mesh.faces.size())));
  return g;
}

Result<void> ShellGeometry::updateVertices(const Shell& shell, std::uint32_t first,
                                           std::uint32_t count) {
  CHECK(first + count <= vertexCount_ && shell.vertexCount() == vertexCount_);
  std::vector<ShellVertex> v(count);
  std::vector<ShellVertexParams> p(count);
  for (std::uint32_t k = 0; k < count; ++k) {
    const std::uint32_t i = first + k;
    put(v[k].flat, shell.mesh.flat[i] - flatOrigin_);
    put(v[k].curved, shell.mesh.curved[i] - curvedOrigin_);
    put(v[k].x, shell.frames[i].x);
    put(v[k].y, shell.frames[i].y);
    put(v[k].n, shell.frames[i].n);
    p[k].front = float(shell.front[i]);
    p[k].back = float(shell.back[i]);
    p[k].offset = shell.offset.empty() ? 0.0f : float(shell.offset[i]);
    glm::vec4 o = shell.overlay.empty() ? glm::vec4(0.0f) : shell.overlay[i];
    for (int c = 0; c < 4; ++c) p[k].overlay[c] = o[c];
  }
  TV_TRY(vertices_.write(*device_, *allocator_, sizeof(ShellVertex) * first, v.data(),
                         sizeof(ShellVertex) * count));
  return params_.write(*device_, *allocator_, sizeof(ShellVertexParams) * first, p.data(),
                       sizeof(ShellVertexParams) * count);
}

Result<void> ShellGeometry::updateFaces(const Shell& shell, std::uint32_t firstFace,
                                        std::uint32_t faceCount) {
  CHECK(std::size_t(firstFace) + faceCount <= shell.mesh.faces.size());
  std::vector<glm::vec4> n(faceCount);
  for (std::uint32_t k = 0; k < faceCount; ++k) {
    const Face& f = shell.mesh.faces[firstFace + k];
    const auto& c = shell.mesh.curved;
    n[k] = glm::vec4(glm::vec3(faceNormal(c[f[0]], c[f[1]], c[f[2]])), 0.0f);
  }
  return faceNormals_.write(*device_, *allocator_, sizeof(glm::vec4) * firstFace, n.data(),
                            sizeof(glm::vec4) * faceCount);
}

}  // namespace thinvol::gpu
