#include "renderer/VolumeTexture.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include "MarchUniforms.hpp"
#include "scene/Check.hpp"

#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

VkFormat volumeTextureFormat(VoxelType t, float& scale) {
  switch (t) {
    case VoxelType::U8:
      scale = 255.0f;
      return VK_FORMAT_R8_UNORM;
    case VoxelType::U16:
      scale = 65535.0f;
      return VK_FORMAT_R16_UNORM;
    case VoxelType::I16:
      // SNORM maps -32768 and -32767 both to -1: the one value that is off by one.
      scale = 32767.0f;
      return VK_FORMAT_R16_SNORM;
    case VoxelType::F32:
      scale = 1.0f;
      return VK_FORMAT_R32_SFLOAT;
  }
  scale = 1.0f;
  return VK_FORMAT_UNDEFINED;
}

namespace {

constexpr const char* kTooLarge = "volume too large for the GPU";

std::string mib(VkDeviceSize bytes) {
  return std::to_string((bytes + (VkDeviceSize(1) << 20) - 1) >> 20) + " MiB";
}

// The split of one axis of c cells into pieces of at most `cells` cells.
int piecesFor(int c, int cells) {
  return c <= 0 ? 1 : (c + cells - 1) / cells;
}

// Copies the voxels of one piece, slab of z-slices by slab, into its image.
void uploadPiece(const Device& device, const Volume& volume, const Buffer& staging,
                 VkDeviceSize stagingBytes, VkImage image, glm::ivec3 lo, glm::ivec3 size) {
  const std::size_t bpv = bytesPerVoxel(volume.type());
  const VkDeviceSize rowBytes = VkDeviceSize(size.x) * bpv;
  const VkDeviceSize sliceBytes = rowBytes * VkDeviceSize(size.y);
  const int slicesPerSlab =
      int(std::clamp<VkDeviceSize>(stagingBytes / sliceBytes, 1, VkDeviceSize(size.z)));
  const std::byte* src = volume.bytes().data();
  for (int z0 = 0; z0 < size.z; z0 += slicesPerSlab) {
    const int n = std::min(slicesPerSlab, size.z - z0);
    std::byte* dst = staging.mapped();
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < size.y; ++y) {
        const std::size_t from = volume.linearIndex(lo.x, lo.y + y, lo.z + z0 + z) * bpv;
        std::memcpy(dst + VkDeviceSize(z) * sliceBytes + VkDeviceSize(y) * rowBytes, src + from,
                    rowBytes);
      }
    const bool first = z0 == 0, last = z0 + n == size.z;
    device.submitOnce("volume upload", [&](VkCommandBuffer cmd) {
      VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
      b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      b.image = image;
      b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      if (first) {
        b.srcAccessMask = 0;
        b.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                             0, 0, nullptr, 0, nullptr, 1, &b);
      }
      VkBufferImageCopy region{};
      region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.imageOffset = {0, 0, z0};
      region.imageExtent = {std::uint32_t(size.x), std::uint32_t(size.y), std::uint32_t(n)};
      vkCmdCopyBufferToImage(cmd, staging.handle(), image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                             &region);
      if (last) {
        b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
        b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        b.newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                             VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, 0, nullptr, 0, nullptr, 1,
                             &b);
      }
    });
  }
}

}  // namespace

Result<VolumeTexture> VolumeTexture::upload(const Device& device, MemoryAllocator& allocator,
                                            const Volume& volume,
                                            const VolumeTextureLimits& limits) {
  CHECK(!volume.empty());
  VolumeTexture tex;
  tex.dims_ = volume.dims();
  VkFormat format = volumeTextureFormat(volume.type(), tex.valueScale_);
  const glm::ivec3 d = volume.dims();
  const std::size_t bpv = bytesPerVoxel(volume.type());
  const VkDeviceSize budget = device.deviceLocalBudget();
  const std::uint32_t maxDim =
      limits.maxDim > 0 ? std::min(limits.maxDim, device.properties().limits.maxImageDimension3D)
                        : device.properties().limits.maxImageDimension3D;
  VkDeviceSize maxBytes = limits.maxPieceBytes > 0 ? limits.maxPieceBytes : budget;
  CHECK(maxDim >= 2);

  // Bricking: pieces of at most maxDim voxels (cells + 1) per axis, then
  // halved along the longest axis until one piece fits maxBytes.
  const glm::ivec3 c = d - glm::ivec3(1);  // cells per axis
  glm::ivec3 cells = glm::max(c, glm::ivec3(1));
  for (int a = 0; a < 3; ++a) cells[a] = std::min(cells[a], int(maxDim) - 1);
  auto pieceBytes = [&] {
    VkDeviceSize b = bpv;
    for (int a = 0; a < 3; ++a) b *= VkDeviceSize(std::min(cells[a], c[a]) + 1);
    return b;
  };
  while (pieceBytes() > maxBytes) {
    int a = 0;
    for (int k = 1; k < 3; ++k)
      if (std::min(cells[k], c[k]) > std::min(cells[a], c[a])) a = k;
    if (std::min(cells[a], c[a]) <= 1) break;
    cells[a] = (std::min(cells[a], c[a]) + 1) / 2;
  }
  glm::ivec3 grid;
  for (int a = 0; a < 3; ++a) grid[a] = piecesFor(c[a], cells[a]);
  const int count = grid.x * grid.y * grid.z;
  if (count > kMaxPieces || pieceBytes() > maxBytes)
    return Error{ErrorCode::Unsupported, "gpu",
                 std::string(kTooLarge) + ": " + std::to_string(d.x) + "x" + std::to_string(d.y) +
                     "x" + std::to_string(d.z) + " voxels need " + std::to_string(count) +
                     " texture pieces of at most " + std::to_string(maxDim) + " voxels and " +
                     mib(maxBytes) + " each, more than the " + std::to_string(kMaxPieces) +
                     " the shaders take"};
  VkDeviceSize total = 0;
  for (int z = 0; z < grid.z; ++z)
    for (int y = 0; y < grid.y; ++y)
      for (int x = 0; x < grid.x; ++x) {
        const glm::ivec3 p(x, y, z), lo = p * cells;
        VkDeviceSize b = bpv;
        for (int a = 0; a < 3; ++a) b *= VkDeviceSize(std::min(cells[a], c[a] - lo[a]) + 1);
        total += b;
      }
  if (total > budget)
    return Error{ErrorCode::Unsupported, "gpu",
                 std::string(kTooLarge) + ": " + mib(total) +
                     " of textures exceed the device-local budget of " + mib(budget)};
  tex.pieceGrid_ = grid;
  tex.pieceCells_ = cells;

  VkFormatProperties fp;
  vkGetPhysicalDeviceFormatProperties(device.physical(), format, &fp);
  const VkFormatFeatureFlags need =
      VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
  if ((fp.optimalTilingFeatures & need) != need)
    return Error{ErrorCode::Unsupported, "gpu",
                 std::string("the device cannot sample ") + std::string(toString(volume.type())) +
                     " 3-D textures"};
  // A volume with non-finite voxels is filtered in the shader: a NaN texel
  // must make its sample NaN (missing) exactly as on the CPU, which a
  // texture unit's filter does not promise.
  tex.hardwareFilter_ =
      (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT) &&
      volume.nonFiniteCount() == 0;

  // Staging of at most ~32 MiB (at least one slice of the largest piece).
  const VkDeviceSize sliceBytes =
      VkDeviceSize(std::min(cells.x, c.x) + 1) * VkDeviceSize(std::min(cells.y, c.y) + 1) * bpv;
  const VkDeviceSize stagingBytes = std::max(sliceBytes, VkDeviceSize(32) << 20);
  auto staging =
      Buffer::create(device, allocator, std::min(stagingBytes, std::max(sliceBytes, pieceBytes())),
                     VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::Upload, "volume staging");
  if (!staging) return staging.error();
  for (int z = 0; z < grid.z; ++z)
    for (int y = 0; y < grid.y; ++y)
      for (int x = 0; x < grid.x; ++x) {
        const glm::ivec3 lo = glm::ivec3(x, y, z) * cells;
        glm::ivec3 size;
        for (int a = 0; a < 3; ++a) size[a] = std::min(cells[a], c[a] - lo[a]) + 1;
        VkImageCreateInfo info =
            imageInfo(VK_IMAGE_TYPE_3D, format,
                      {std::uint32_t(size.x), std::uint32_t(size.y), std::uint32_t(size.z)},
                      VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT);
        auto img = GpuImage::create(device, allocator, info, VK_IMAGE_VIEW_TYPE_3D,
                                    "volume texture piece " + std::to_string(tex.pieces_.size()));
        if (!img) {
          if (img.error().what == "out of GPU memory")
            return Error{ErrorCode::Unsupported, "gpu",
                         std::string(kTooLarge) + ": out of GPU memory for " + mib(total)};
          return img.error();
        }
        uploadPiece(device, volume, *staging, staging->size(), img->handle(), lo, size);
        tex.pieces_.push_back(std::move(*img));
      }

  // The min/max bricks for empty-space skipping (none: skipping stays off).
  const BrickGrid& g = volume.bricks();
  const glm::ivec3 expected = (d + glm::ivec3(g.brickSize - 1)) / g.brickSize;
  const std::size_t nb = std::size_t(g.count.x) * g.count.y * g.count.z;
  const bool bricksValid =
      g.count == expected && g.minValue.size() == nb && g.maxValue.size() == nb && nb > 0;
  std::vector<glm::vec2> ranges(bricksValid ? nb : 1, glm::vec2(0.0f));
  for (std::size_t i = 0; bricksValid && i < nb; ++i)
    ranges[i] = glm::vec2(g.minValue[i], g.maxValue[i]);
  if (bricksValid) {
    tex.brickCount_ = g.count;
    tex.brickSize_ = g.brickSize;
  }
  const VkDeviceSize rangeBytes = ranges.size() * sizeof(glm::vec2);
  auto bricks =
      Buffer::create(device, allocator, rangeBytes,
                     VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                     MemoryUsage::DeviceLocal, "volume brick ranges");
  if (!bricks) return bricks.error();
  TV_TRY(bricks->write(device, allocator, 0, ranges.data(), rangeBytes));
  tex.bricks_ = std::move(*bricks);

  // The pre-integration table, written by prepare() when needed.
  auto table = createPreintegrationBuffer(device, allocator);
  if (!table) return table.error();
  tex.table_ = std::move(*table);
  // Binding 10 of the paged variant, never read here but bound; binding 11
  // counts the pixels whose march skipped empty bricks.
  auto noPages =
      Buffer::create(device, allocator, kNoPageTableBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                     MemoryUsage::Upload, "no page table");
  if (!noPages) return noPages.error();
  std::memset(noPages->mapped(), 0, noPages->size());
  tex.noPages_ = std::move(*noPages);
  auto feedback = createFeedbackBuffer(device, allocator, "volume feedback");
  if (!feedback) return feedback.error();
  tex.feedback_ = std::move(*feedback);

  tex.sampler_ = createVolumeSampler(device, tex.hardwareFilter_, "volume sampler");
  return tex;
}

void prepareMarch(const RenderParams& p, double minSpacing, bool haveBricks, Buffer& table, PreintegrationTable& tableCpu, MarchUniforms& u) {
  const bool preintegrated = p.mode == RenderMode::Dvr && p.preintegrated;
  const double h = std::max(1e-6, p.stepVoxels) * minSpacing;
  if (preintegrated) {
    const int n = PreintegrationTable::kDefaultSize;
    const PreintegrationTable::Key key{p.tfMin, p.tfMax, p.opacityScale, h, minSpacing, n};
    if (tableCpu.size == 0 || !(tableCpu.key == key)) {
      tableCpu = PreintegrationTable::build(p, h, minSpacing, n);
      auto* dst = reinterpret_cast<glm::vec4*>(table.mapped());
      for (std::size_t i = 0; i < tableCpu.entries.size(); ++i)
        dst[i] = glm::vec4(tableCpu.entries[i]);
    }
  }
  u.flags = glm::ivec4(p.emptySpaceSkipping && haveBricks ? 1 : 0, preintegrated ? 1 : 0,
                       p.constantThickness ? 1 : 0, 0);
  const PreintegrationTable& t = tableCpu;
  u.preint = preintegrated ? glm::vec4(float(t.vMin), float(double(t.size - 1) / (t.vMax - t.vMin)),
                                       float(t.size), float(t.step))
                           : glm::vec4(0.0f, 1.0f, 2.0f, 1.0f);
  u.thickness = glm::vec4(float(kMaxThicknessScale), 0.0f, 0.0f, 0.0f);
}

Result<Buffer> createFeedbackBuffer(const Device& device, MemoryAllocator& allocator,
                                    const char* name) {
  auto fb = Buffer::create(device, allocator, 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                           MemoryUsage::Readback, name);
  if (!fb) return fb.error();
  resetFeedback(*fb);
  return std::move(*fb);
}

void resetFeedback(Buffer& feedback) {
  std::memset(feedback.mapped(), 0, feedback.size());
}

glm::u64vec2 readFeedback(const Buffer& feedback) {
  std::uint32_t v[2];
  std::memcpy(v, feedback.mapped(), sizeof(v));
  return {v[0], v[1]};
}

Result<Buffer> createPreintegrationBuffer(const Device& device, MemoryAllocator& allocator) {
  const int n = PreintegrationTable::kDefaultSize;
  auto table = Buffer::create(device, allocator, VkDeviceSize(n) * n * sizeof(glm::vec4),
                              VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryUsage::Upload,
                              "pre-integration table");
  if (!table) return table.error();
  std::memset(table->mapped(), 0, table->size());
  return std::move(*table);
}

DeviceHandle<VkSampler> createVolumeSampler(const Device& device, bool linear, const char* name) {
  VkSamplerCreateInfo s{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  s.magFilter = s.minFilter = linear ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
  s.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  s.addressModeU = s.addressModeV = s.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  s.maxLod = 0.0f;
  VkSampler sampler = VK_NULL_HANDLE;
  CHECK_VK(vkCreateSampler(device.handle(), &s, nullptr, &sampler));
  device.setName(sampler, VK_OBJECT_TYPE_SAMPLER, name);
  return DeviceHandle<VkSampler>(device.handle(), sampler, vkDestroySampler);
}

void VolumeTexture::prepare(const RenderParams& p, double minSpacing, MarchUniforms& u) {
  prepareMarch(p, minSpacing, hasBricks(), table_, tableCpu_, u);
  u.bricks = glm::ivec4(glm::max(brickCount_, glm::ivec3(1)), brickSize_);
  u.pieceGrid = glm::ivec4(pieceGrid_, pieceCount());
  u.pieceCells = glm::ivec4(pieceCells_, 0);
}

VolumeBinding VolumeTexture::binding() const {
  VolumeBinding b;
  for (int i = 0; i < kMaxPieces; ++i)
    b.images[std::size_t(i)] = {sampler(), pieceView(i < pieceCount() ? i : 0),
                                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  b.bricks = brickRanges();
  b.table = preintegration();
  b.pageTable = {noPages_.handle(), 0, kNoPageTableBytes};
  b.feedback = {feedback_.handle(), 0, feedback_.size()};
  b.hardwareFilter = hardwareFilter_;
  b.pieces = pieceCount() > 1;
  return b;
}

}  // namespace thinvol::gpu
