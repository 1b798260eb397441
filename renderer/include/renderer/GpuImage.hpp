// A VkImage (optimal tiling) with its sub-allocation and one view.
#pragma once

#include <string>

#include "renderer/DeviceHandle.hpp"
#include "renderer/MemoryAllocator.hpp"

namespace thinvol::gpu {

// The description every image of ours shares: one mip level, one layer, one
// sample, optimal tiling, exclusive, undefined initial layout.
VkImageCreateInfo imageInfo(VkImageType type, VkFormat format, VkExtent3D extent,
                            VkImageUsageFlags usage);

class GpuImage {
 public:
  GpuImage() = default;
  static Result<GpuImage> create(const Device& device, MemoryAllocator& allocator,
                                 const VkImageCreateInfo& info, VkImageViewType viewType,
                                 const std::string& name);
  ~GpuImage() { release(); }
  GpuImage(const GpuImage&) = delete;
  GpuImage& operator=(const GpuImage&) = delete;
  GpuImage(GpuImage&& o) noexcept { *this = std::move(o); }
  GpuImage& operator=(GpuImage&& o) noexcept;

  VkImage handle() const { return image_.get(); }
  VkImageView view() const { return view_.get(); }
  VkFormat format() const { return format_; }
  VkExtent3D extent() const { return extent_; }

 private:
  void release();
  DeviceHandle<VkImage> image_;
  DeviceHandle<VkImageView> view_;
  Allocation allocation_;
  MemoryAllocator* allocator_ = nullptr;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkExtent3D extent_{0, 0, 0};
};

}  // namespace thinvol::gpu
