#include "DesktopSwapchain.hpp"

#include <algorithm>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::app {

namespace {

// UNORM first: the view image is stored as round(255 v) of the renderer's
// (linear, premultiplied) values, exactly what `thinvol render` writes to its
// PNG, so the window shows the same bytes. An sRGB-only surface gets the
// values through the sRGB encode's inverse instead (the renderer's external
// pass pre-decodes them, see renderer/ExternalTarget.hpp).
VkSurfaceFormatKHR chooseFormat(VkPhysicalDevice pd, VkSurfaceKHR surface) {
  std::uint32_t n = 0;
  CHECK_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface, &n, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(n);
  CHECK_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface, &n, formats.data()));
  CHECK(!formats.empty());
  for (VkFormat want : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_SRGB,
                        VK_FORMAT_R8G8B8A8_SRGB})
    for (const auto& f : formats)
      if (f.format == want && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return f;
  return formats.front();
}

}  // namespace

DesktopSwapchain::DesktopSwapchain(const gpu::Device& device, VkSurfaceKHR surface)
    : device_(device), surface_(surface) {
  VkSurfaceFormatKHR f = chooseFormat(device.physical(), surface);
  CHECK(f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM ||
        f.format == VK_FORMAT_B8G8R8A8_SRGB || f.format == VK_FORMAT_R8G8B8A8_SRGB);
  format_ = f.format;
  colorSpace_ = f.colorSpace;
  VkDevice d = device.handle();

  // The renderer writes the view into the image (left in colour-attachment
  // layout, possibly then read back for --screenshot) before the pass; the
  // pass loads it, clears the panel's area and draws the panel over it.
  VkAttachmentDescription color{};
  color.format = format_;
  color.samples = VK_SAMPLE_COUNT_1_BIT;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  color.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  color.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
  VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &ref;
  VkSubpassDependency dep{};
  dep.srcSubpass = VK_SUBPASS_EXTERNAL;
  dep.dstSubpass = 0;
  dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  dep.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  rp.attachmentCount = 1;
  rp.pAttachments = &color;
  rp.subpassCount = 1;
  rp.pSubpasses = &subpass;
  rp.dependencyCount = 1;
  rp.pDependencies = &dep;
  CHECK_VK(vkCreateRenderPass(d, &rp, nullptr, &renderPass_));
  device.setName(renderPass_, VK_OBJECT_TYPE_RENDER_PASS, "desktop panel pass");

  VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  CHECK_VK(vkCreateSemaphore(d, &si, nullptr, &acquired_));
  device.setName(acquired_, VK_OBJECT_TYPE_SEMAPHORE, "desktop image acquired");
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  CHECK_VK(vkCreateFence(d, &fi, nullptr, &inFlight_));
  device.setName(inFlight_, VK_OBJECT_TYPE_FENCE, "desktop frame fence");
  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = device.queueFamily();
  CHECK_VK(vkCreateCommandPool(d, &pi, nullptr, &pool_));
  device.setName(pool_, VK_OBJECT_TYPE_COMMAND_POOL, "desktop command pool");
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  CHECK_VK(vkAllocateCommandBuffers(d, &ai, &cmd_));
  device.setName(cmd_, VK_OBJECT_TYPE_COMMAND_BUFFER, "desktop frame commands");
}

DesktopSwapchain::~DesktopSwapchain() {
  VkDevice d = device_.handle();
  vkDeviceWaitIdle(d);
  destroyImages();
  if (swapchain_) vkDestroySwapchainKHR(d, swapchain_, nullptr);
  vkDestroyCommandPool(d, pool_, nullptr);
  vkDestroyFence(d, inFlight_, nullptr);
  vkDestroySemaphore(d, acquired_, nullptr);
  vkDestroyRenderPass(d, renderPass_, nullptr);
}

void DesktopSwapchain::destroyImages() {
  VkDevice d = device_.handle();
  for (VkFramebuffer f : framebuffers_) vkDestroyFramebuffer(d, f, nullptr);
  for (VkImageView v : views_) vkDestroyImageView(d, v, nullptr);
  for (VkSemaphore s : renderDone_) vkDestroySemaphore(d, s, nullptr);
  framebuffers_.clear();
  views_.clear();
  renderDone_.clear();
  images_.clear();
}

void DesktopSwapchain::recreate(std::uint32_t width, std::uint32_t height) {
  VkDevice d = device_.handle();
  // The whole device, not just the last frame's fence: a present may still
  // wait on a render-done semaphore, which the fence does not cover.
  CHECK_VK(vkDeviceWaitIdle(d));
  destroyImages();
  VkSurfaceCapabilitiesKHR caps;
  CHECK_VK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(device_.physical(), surface_, &caps));
  // src: --screenshot reads it back; dst: the renderer copies an unchanged
  // frame in (ExternalImage::transferDst).
  VkImageUsageFlags usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                            VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  CHECK((caps.supportedUsageFlags & usage) == usage);
  if (caps.currentExtent.width != UINT32_MAX) {
    extent_ = caps.currentExtent;
  } else {
    extent_.width = std::clamp(width, caps.minImageExtent.width, caps.maxImageExtent.width);
    extent_.height = std::clamp(height, caps.minImageExtent.height, caps.maxImageExtent.height);
  }
  minImageCount_ = std::max(2u, caps.minImageCount);
  std::uint32_t count = caps.minImageCount + 1;
  if (caps.maxImageCount > 0) count = std::min(count, caps.maxImageCount);
  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = surface_;
  ci.minImageCount = count;
  ci.imageFormat = format_;
  ci.imageColorSpace = colorSpace_;
  ci.imageExtent = extent_;
  ci.imageArrayLayers = 1;
  ci.imageUsage = usage;
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = caps.currentTransform;
  ci.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                          ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
                          : VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha &
                                                        -caps.supportedCompositeAlpha);
  // FIFO is always there; it also keeps an idle window from spinning.
  ci.presentMode = VK_PRESENT_MODE_FIFO_KHR;
  ci.clipped = VK_TRUE;
  VkSwapchainKHR old = swapchain_;
  ci.oldSwapchain = old;
  CHECK_VK(vkCreateSwapchainKHR(d, &ci, nullptr, &swapchain_));
  if (old) vkDestroySwapchainKHR(d, old, nullptr);
  device_.setName(swapchain_, VK_OBJECT_TYPE_SWAPCHAIN_KHR, "desktop swapchain");

  std::uint32_t n = 0;
  CHECK_VK(vkGetSwapchainImagesKHR(d, swapchain_, &n, nullptr));
  images_.resize(n);
  CHECK_VK(vkGetSwapchainImagesKHR(d, swapchain_, &n, images_.data()));
  for (std::uint32_t i = 0; i < n; ++i) {
    std::string tag = " " + std::to_string(i);
    device_.setName(images_[i], VK_OBJECT_TYPE_IMAGE, "desktop swapchain image" + tag);
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = images_[i];
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format_;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView view;
    CHECK_VK(vkCreateImageView(d, &vi, nullptr, &view));
    views_.push_back(view);
    device_.setName(view, VK_OBJECT_TYPE_IMAGE_VIEW, "desktop swapchain view" + tag);
    VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fi.renderPass = renderPass_;
    fi.attachmentCount = 1;
    fi.pAttachments = &view;
    fi.width = extent_.width;
    fi.height = extent_.height;
    fi.layers = 1;
    VkFramebuffer fb;
    CHECK_VK(vkCreateFramebuffer(d, &fi, nullptr, &fb));
    framebuffers_.push_back(fb);
    device_.setName(fb, VK_OBJECT_TYPE_FRAMEBUFFER, "desktop framebuffer" + tag);
    VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore s;
    CHECK_VK(vkCreateSemaphore(d, &si, nullptr, &s));
    renderDone_.push_back(s);
    device_.setName(s, VK_OBJECT_TYPE_SEMAPHORE, "desktop render done" + tag);
  }
}

void DesktopSwapchain::waitIdle() {
  if (!submitted_) return;
  CHECK_VK(vkWaitForFences(device_.handle(), 1, &inFlight_, VK_TRUE, UINT64_MAX));
}

bool DesktopSwapchain::begin(Frame& frame) {
  waitIdle();
  VkResult r = vkAcquireNextImageKHR(device_.handle(), swapchain_, UINT64_MAX, acquired_,
                                     VK_NULL_HANDLE, &frame.imageIndex);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) return false;
  if (r != VK_SUBOPTIMAL_KHR) CHECK_VK(r);  // suboptimal still signals: draw, then recreate
  frame.image = images_[frame.imageIndex];
  frame.framebuffer = framebuffers_[frame.imageIndex];
  frame.cmd = cmd_;
  CHECK_VK(vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  CHECK_VK(vkBeginCommandBuffer(cmd_, &bi));
  return true;
}

bool DesktopSwapchain::end(const Frame& frame) {
  CHECK_VK(vkEndCommandBuffer(frame.cmd));
  // The renderer's submission, before this one on the same queue, waited on
  // the acquire semaphore (unless the frame drew no view).
  VkPipelineStageFlags wait = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = frame.acquireWaited ? 0 : 1;
  si.pWaitSemaphores = &acquired_;
  si.pWaitDstStageMask = &wait;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &frame.cmd;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &renderDone_[frame.imageIndex];
  CHECK_VK(vkResetFences(device_.handle(), 1, &inFlight_));
  CHECK_VK(vkQueueSubmit(device_.queue(), 1, &si, inFlight_));
  submitted_ = true;
  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &renderDone_[frame.imageIndex];
  pi.swapchainCount = 1;
  pi.pSwapchains = &swapchain_;
  pi.pImageIndices = &frame.imageIndex;
  VkResult r = vkQueuePresentKHR(device_.queue(), &pi);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) return false;
  CHECK_VK(r);
  return true;
}

}  // namespace thinvol::app
