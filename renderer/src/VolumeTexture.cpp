#include "renderer/VolumeTexture.hpp"

#include <algorithm>
#include <cstring>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

namespace {

VkFormat formatOf(VoxelType t, float& scale) {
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

constexpr const char* kTooLarge = "volume too large for the GPU (bricking not implemented yet)";

}  // namespace

Result<VolumeTexture> VolumeTexture::upload(const Device& device, MemoryAllocator& allocator,
                                            const Volume& volume) {
  CHECK(!volume.empty());
  VolumeTexture tex;
  tex.dims_ = volume.dims();
  VkFormat format = formatOf(volume.type(), tex.valueScale_);
  const glm::ivec3 d = volume.dims();
  const std::uint32_t maxDim = device.properties().limits.maxImageDimension3D;
  if (std::uint32_t(std::max({d.x, d.y, d.z})) > maxDim)
    return Error{ErrorCode::Unsupported, "gpu",
                 std::string(kTooLarge) + ": a dimension exceeds " + std::to_string(maxDim)};
  if (VkDeviceSize(volume.byteSize()) > device.deviceLocalBudget())
    return Error{ErrorCode::Unsupported, "gpu", kTooLarge};

  VkFormatProperties fp;
  vkGetPhysicalDeviceFormatProperties(device.physical(), format, &fp);
  const VkFormatFeatureFlags need =
      VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
  if ((fp.optimalTilingFeatures & need) != need)
    return Error{ErrorCode::Unsupported, "gpu",
                 std::string("the device cannot sample ") + std::string(toString(volume.type())) +
                     " 3-D textures"};
  tex.hardwareFilter_ =
      fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;

  VkImageCreateInfo info = imageInfo(VK_IMAGE_TYPE_3D, format,
                                     {std::uint32_t(d.x), std::uint32_t(d.y), std::uint32_t(d.z)},
                                     VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT);
  auto img = GpuImage::create(device, allocator, info, VK_IMAGE_VIEW_TYPE_3D, "volume texture");
  if (!img) {
    if (img.error().what == "out of GPU memory")
      return Error{ErrorCode::Unsupported, "gpu", kTooLarge};
    return img.error();
  }
  tex.image_ = std::move(*img);

  // Staging in slabs of whole z-slices, at most ~32 MiB each.
  const VkDeviceSize sliceBytes = VkDeviceSize(d.x) * d.y * bytesPerVoxel(volume.type());
  const int slicesPerSlab =
      int(std::clamp<VkDeviceSize>((VkDeviceSize(32) << 20) / sliceBytes, 1, VkDeviceSize(d.z)));
  auto staging =
      Buffer::create(device, allocator, sliceBytes * slicesPerSlab,
                     VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::Upload, "volume staging");
  if (!staging) return staging.error();
  const VkImage image = tex.image_.handle();
  for (int z0 = 0; z0 < d.z; z0 += slicesPerSlab) {
    const int n = std::min(slicesPerSlab, d.z - z0);
    std::memcpy(staging->mapped(), volume.bytes().data() + sliceBytes * VkDeviceSize(z0),
                sliceBytes * n);
    const bool first = z0 == 0, last = z0 + n == d.z;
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
      region.imageExtent = {std::uint32_t(d.x), std::uint32_t(d.y), std::uint32_t(n)};
      vkCmdCopyBufferToImage(cmd, staging->handle(), image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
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

  VkSamplerCreateInfo s{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  s.magFilter = s.minFilter = tex.hardwareFilter_ ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
  s.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  // Clamp to edge = the CPU's clamp of the index to [0, dims-1].
  s.addressModeU = s.addressModeV = s.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  s.maxLod = 0.0f;
  VkSampler sampler = VK_NULL_HANDLE;
  CHECK_VK(vkCreateSampler(device.handle(), &s, nullptr, &sampler));
  tex.sampler_ = DeviceHandle<VkSampler>(device.handle(), sampler, vkDestroySampler);
  device.setName(sampler, VK_OBJECT_TYPE_SAMPLER, "volume sampler");
  return tex;
}

}  // namespace thinvol::gpu
