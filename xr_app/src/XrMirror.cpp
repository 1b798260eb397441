#include "XrMirror.hpp"

#include <algorithm>

#include "XrEyeUpload.hpp"
#include "renderer/VulkanCheck.hpp"

namespace thinvol::app {

namespace {

bool isBgra(VkFormat f) {
  return f == VK_FORMAT_B8G8R8A8_SRGB || f == VK_FORMAT_B8G8R8A8_UNORM;
}

}  // namespace

Result<std::unique_ptr<XrMirror>> XrMirror::open(int width, int height,
                                                 gpu::RendererOptions& options) {
  auto window = DesktopWindow::open(width, height, "thinvol xr mirror (left eye)");
  if (!window) return window.error();
  std::unique_ptr<XrMirror> m(new XrMirror);
  m->window_ = std::move(*window);
  m->width_ = width;
  m->height_ = height;
  for (const char* e : m->window_->instanceExtensions()) options.instance.extensions.push_back(e);
  options.device.extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  XrMirror* self = m.get();
  auto inner = options.instance.createHook;
  options.instance.createHook = [self, inner](const VkInstanceCreateInfo& info, VkInstance* out) {
    VkResult r = inner ? inner(info, out) : vkCreateInstance(&info, nullptr, out);
    if (r == VK_SUCCESS) {
      self->instance_ = *out;
      if (self->window_->createSurface(*out, &self->surface_) != VK_SUCCESS)
        self->surface_ = VK_NULL_HANDLE;
    }
    return r;
  };
  options.device.queueFamilyFilter = [self](VkPhysicalDevice pd, std::uint32_t family) {
    VkBool32 ok = VK_FALSE;
    return self->surface_ &&
           vkGetPhysicalDeviceSurfaceSupportKHR(pd, family, self->surface_, &ok) == VK_SUCCESS &&
           ok == VK_TRUE;
  };
  return m;
}

XrMirror::~XrMirror() {
  if (device_) {
    VkDevice dev = device_->handle();
    vkDeviceWaitIdle(dev);
    destroySwapchain();
    if (readback_) vkDestroyBuffer(dev, readback_, nullptr);
    if (readbackMemory_) vkFreeMemory(dev, readbackMemory_, nullptr);
    if (fence_) vkDestroyFence(dev, fence_, nullptr);
    if (acquired_) vkDestroySemaphore(dev, acquired_, nullptr);
    if (pool_) vkDestroyCommandPool(dev, pool_, nullptr);
  }
  // The surface belongs to the renderer's instance, which outlives this.
  if (surface_ && instance_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
}

void XrMirror::start(const gpu::Device& device, bool screenshot) {
  CHECK_MSG(surface_ != VK_NULL_HANDLE, "no Vulkan surface for the mirror window");
  device_ = &device;
  screenshot_ = screenshot;
  VkDevice dev = device.handle();
  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = device.queueFamily();
  CHECK_VK(vkCreateCommandPool(dev, &pi, nullptr, &pool_));
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  CHECK_VK(vkAllocateCommandBuffers(dev, &ai, &cmd_));
  VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  CHECK_VK(vkCreateSemaphore(dev, &si, nullptr, &acquired_));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  CHECK_VK(vkCreateFence(dev, &fi, nullptr, &fence_));
  if (screenshot_) {
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = VkDeviceSize(width_) * height_ * 4;
    bi.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    CHECK_VK(vkCreateBuffer(dev, &bi, nullptr, &readback_));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(dev, readback_, &req);
    const auto& mp = device.memoryProperties();
    const VkMemoryPropertyFlags want =
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    std::uint32_t type = mp.memoryTypeCount;
    for (std::uint32_t i = 0; i < mp.memoryTypeCount && type == mp.memoryTypeCount; ++i)
      if ((req.memoryTypeBits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want)
        type = i;
    CHECK_MSG(type < mp.memoryTypeCount, "no host-visible memory for the mirror screenshot");
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = type;
    CHECK_VK(vkAllocateMemory(dev, &alloc, nullptr, &readbackMemory_));
    CHECK_VK(vkBindBufferMemory(dev, readback_, readbackMemory_, 0));
    CHECK_VK(vkMapMemory(dev, readbackMemory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
  }
  createSwapchain();
}

void XrMirror::createSwapchain() {
  VkPhysicalDevice pd = device_->physical();
  VkSurfaceCapabilitiesKHR caps;
  CHECK_VK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(pd, surface_, &caps));
  std::uint32_t n = 0;
  CHECK_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface_, &n, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(n);
  CHECK_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface_, &n, formats.data()));
  format_ = VK_FORMAT_UNDEFINED;
  VkColorSpaceKHR space = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
  for (VkFormat want : {VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_B8G8R8A8_UNORM,
                        VK_FORMAT_R8G8B8A8_UNORM})
    for (const auto& f : formats)
      if (format_ == VK_FORMAT_UNDEFINED && f.format == want) {
        format_ = f.format;
        space = f.colorSpace;
      }
  CHECK_MSG(format_ != VK_FORMAT_UNDEFINED, "the mirror window offers no 8-bit RGBA format");
  CHECK_VK(vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface_, &n, nullptr));
  std::vector<VkPresentModeKHR> modes(n);
  CHECK_VK(vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface_, &n, modes.data()));
  mode_ = VK_PRESENT_MODE_FIFO_KHR;
  for (VkPresentModeKHR want : {VK_PRESENT_MODE_IMMEDIATE_KHR, VK_PRESENT_MODE_MAILBOX_KHR})
    if (std::find(modes.begin(), modes.end(), want) != modes.end()) mode_ = want;
  extent_ = caps.currentExtent.width != UINT32_MAX
                ? caps.currentExtent
                : VkExtent2D{std::uint32_t(width_), std::uint32_t(height_)};
  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = surface_;
  ci.minImageCount = std::max(caps.minImageCount, 3u);
  if (caps.maxImageCount > 0) ci.minImageCount = std::min(ci.minImageCount, caps.maxImageCount);
  ci.imageFormat = format_;
  ci.imageColorSpace = space;
  ci.imageExtent = extent_;
  ci.imageArrayLayers = 1;
  ci.imageUsage =
      VK_IMAGE_USAGE_TRANSFER_DST_BIT |
      (screenshot_ ? VkImageUsageFlags(VK_IMAGE_USAGE_TRANSFER_SRC_BIT) : VkImageUsageFlags(0));
  CHECK_MSG((caps.supportedUsageFlags & ci.imageUsage) == ci.imageUsage,
            "the mirror window's images cannot be copied into");
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = caps.currentTransform;
  ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  ci.presentMode = mode_;
  ci.clipped = VK_TRUE;
  VkDevice dev = device_->handle();
  CHECK_VK(vkCreateSwapchainKHR(dev, &ci, nullptr, &swapchain_));
  CHECK_VK(vkGetSwapchainImagesKHR(dev, swapchain_, &n, nullptr));
  images_.resize(n);
  CHECK_VK(vkGetSwapchainImagesKHR(dev, swapchain_, &n, images_.data()));
  VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  done_.resize(n);
  for (auto& s : done_) CHECK_VK(vkCreateSemaphore(dev, &si, nullptr, &s));
}

void XrMirror::destroySwapchain() {
  VkDevice dev = device_->handle();
  for (VkSemaphore s : done_) vkDestroySemaphore(dev, s, nullptr);
  done_.clear();
  images_.clear();
  if (swapchain_) vkDestroySwapchainKHR(dev, swapchain_, nullptr);
  swapchain_ = VK_NULL_HANDLE;
}

void XrMirror::show(VkImage image, VkFormat format, int width, int height) {
  window_->pollEvents(0.0);
  (void)window_->takeEvents();
  VkDevice dev = device_->handle();
  if (recreate_) {
    vkDeviceWaitIdle(dev);
    destroySwapchain();
    createSwapchain();
    recreate_ = false;
  }
  std::uint32_t index = 0;
  // Never wait for the window: no free image now, no mirror frame.
  VkResult r = vkAcquireNextImageKHR(dev, swapchain_, 0, acquired_, VK_NULL_HANDLE, &index);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) recreate_ = true;
  if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR) {
    ++skipped_;
    return;
  }
  const bool readBack =
      screenshot_ && int(extent_.width) == width_ && int(extent_.height) == height_;
  VkImage dst = images_[index];
  CHECK_VK(vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  CHECK_VK(vkBeginCommandBuffer(cmd_, &bi));
  recordColorBarrier(cmd_, image, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                     VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                     VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                     VK_PIPELINE_STAGE_TRANSFER_BIT);
  recordColorBarrier(cmd_, dst, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                     VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                     VK_PIPELINE_STAGE_TRANSFER_BIT);
  VkImageBlit blit{};
  blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  blit.srcOffsets[1] = {width, height, 1};
  blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  blit.dstOffsets[1] = {int(extent_.width), int(extent_.height), 1};
  vkCmdBlitImage(cmd_, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, dst,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
  recordColorBarrier(cmd_, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                     VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_ACCESS_TRANSFER_READ_BIT,
                     VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                     VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT);
  VkImageLayout last = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  VkAccessFlags lastAccess = VK_ACCESS_TRANSFER_WRITE_BIT;
  if (readBack) {
    recordColorBarrier(cmd_, dst, last, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, lastAccess,
                       VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyImageToBuffer(cmd_, dst, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_, 1, &region);
    last = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    lastAccess = VK_ACCESS_TRANSFER_READ_BIT;
  }
  recordColorBarrier(cmd_, dst, last, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, lastAccess, 0,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
  CHECK_VK(vkEndCommandBuffer(cmd_));
  VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_TRANSFER_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = 1;
  si.pWaitSemaphores = &acquired_;
  si.pWaitDstStageMask = &waitStage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &done_[index];
  CHECK_VK(vkQueueSubmit(device_->queue(), 1, &si, fence_));
  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &done_[index];
  pi.swapchainCount = 1;
  pi.pSwapchains = &swapchain_;
  pi.pImageIndices = &index;
  r = vkQueuePresentKHR(device_->queue(), &pi);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR)
    recreate_ = true;
  else
    CHECK_VK(r);
  // The blit itself (a small copy) is waited for: the command buffer and,
  // with a screenshot, the read-back are reused next frame.
  CHECK_VK(vkWaitForFences(dev, 1, &fence_, VK_TRUE, UINT64_MAX));
  CHECK_VK(vkResetFences(dev, 1, &fence_));
  ++shown_;
  if (readBack) {
    const bool bgra = isBgra(format_);
    (void)format;
    last_ = ImageRGBA(int(extent_.width), int(extent_.height));
    const auto* in = static_cast<const std::uint8_t*>(mapped_);
    for (int y = 0; y < last_.height; ++y)
      for (int x = 0; x < last_.width; ++x) {
        const std::uint8_t* p = in + (std::size_t(y) * last_.width + x) * 4;
        glm::vec4& px = last_.at(x, y);
        for (int k = 0; k < 3; ++k) px[k] = p[bgra ? 2 - k : k] / 255.0f;
        px.a = 1.0f;
      }
  }
}

}  // namespace thinvol::app
