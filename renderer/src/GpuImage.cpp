#include "renderer/GpuImage.hpp"

#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

VkImageCreateInfo imageInfo(VkImageType type, VkFormat format, VkExtent3D extent,
                            VkImageUsageFlags usage) {
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = type;
  info.format = format;
  info.extent = extent;
  info.mipLevels = 1;
  info.arrayLayers = 1;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  return info;
}

Result<GpuImage> GpuImage::create(const Device& device, MemoryAllocator& allocator,
                                  const VkImageCreateInfo& info, VkImageViewType viewType,
                                  const std::string& name) {
  VkImage raw = VK_NULL_HANDLE;
  CHECK_VK(vkCreateImage(device.handle(), &info, nullptr, &raw));
  GpuImage img;
  img.image_ = DeviceHandle<VkImage>(device.handle(), raw, vkDestroyImage);
  img.format_ = info.format;
  img.extent_ = info.extent;
  device.setName(raw, VK_OBJECT_TYPE_IMAGE, name);
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device.handle(), raw, &req);
  auto a = allocator.allocate(req, MemoryUsage::DeviceLocal, info.tiling == VK_IMAGE_TILING_LINEAR,
                              name.c_str());
  if (!a) return a.error();
  img.allocation_ = *a;
  img.allocator_ = &allocator;
  CHECK_VK(vkBindImageMemory(device.handle(), raw, a->memory, a->offset));

  VkImageViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  viewInfo.image = raw;
  viewInfo.viewType = viewType;
  viewInfo.format = info.format;
  const bool depth = info.format == VK_FORMAT_D32_SFLOAT || info.format == VK_FORMAT_D16_UNORM ||
                     info.format == VK_FORMAT_X8_D24_UNORM_PACK32;
  viewInfo.subresourceRange = {
      VkImageAspectFlags(depth ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT), 0, 1, 0,
      info.arrayLayers};  // every layer (a 2D_ARRAY view of a multiview target)
  VkImageView view = VK_NULL_HANDLE;
  CHECK_VK(vkCreateImageView(device.handle(), &viewInfo, nullptr, &view));
  img.view_ = DeviceHandle<VkImageView>(device.handle(), view, vkDestroyImageView);
  device.setName(view, VK_OBJECT_TYPE_IMAGE_VIEW, name + " view");
  return img;
}

GpuImage& GpuImage::operator=(GpuImage&& o) noexcept {
  if (this != &o) {
    release();
    image_ = std::move(o.image_);
    view_ = std::move(o.view_);
    allocation_ = std::exchange(o.allocation_, Allocation{});
    allocator_ = std::exchange(o.allocator_, nullptr);
    format_ = o.format_;
    extent_ = o.extent_;
  }
  return *this;
}

void GpuImage::release() {
  view_.reset();
  image_.reset();
  if (allocator_) allocator_->free(allocation_);
  allocation_ = Allocation{};
  allocator_ = nullptr;
}

}  // namespace thinvol::gpu
