#include "XrSwapchains.hpp"

#include "XrCheck.hpp"
#include "XrEyeUpload.hpp"

namespace thinvol::app {

XrSwapchains::XrSwapchains(const XrProgram& program, std::uint32_t eyes, int width, int height)
    : width_(width), height_(height) {
  XrSession session = program.session();
  std::uint32_t n = 0;
  CHECK_XR(xrEnumerateSwapchainFormats(session, 0, &n, nullptr));
  std::vector<std::int64_t> formats(n);
  CHECK_XR(xrEnumerateSwapchainFormats(session, n, &n, formats.data()));
  // The runtime lists its formats by preference: take its first sRGB
  // 8-bit format, else its first 8-bit UNORM one.
  for (bool wantSrgb : {true, false}) {
    for (std::int64_t f : formats) {
      auto vf = VkFormat(f);
      if (eyeFormatSupported(vf) && eyeFormatIsSrgb(vf) == wantSrgb) {
        format_ = vf;
        break;
      }
    }
    if (format_ != VK_FORMAT_UNDEFINED) break;
  }
  CHECK_MSG(format_ != VK_FORMAT_UNDEFINED,
            "the OpenXR runtime offers no 8-bit RGBA/BGRA swapchain format");

  chains_.resize(eyes);
  for (std::uint32_t e = 0; e < eyes; ++e) {
    XrSwapchainCreateInfo info{XR_TYPE_SWAPCHAIN_CREATE_INFO};
    // Transfer usage for the staging upload and the --capture readback;
    // colour attachment for rendering straight into it later.
    info.usageFlags = XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT |
                      XR_SWAPCHAIN_USAGE_TRANSFER_DST_BIT | XR_SWAPCHAIN_USAGE_TRANSFER_SRC_BIT;
    info.format = format_;
    info.sampleCount = 1;
    info.width = std::uint32_t(width);
    info.height = std::uint32_t(height);
    info.faceCount = 1;
    info.arraySize = 1;
    info.mipCount = 1;
    CHECK_XR(xrCreateSwapchain(session, &info, &chains_[e].swapchain));
    CHECK_XR(xrEnumerateSwapchainImages(chains_[e].swapchain, 0, &n, nullptr));
    chains_[e].images.assign(n, {XR_TYPE_SWAPCHAIN_IMAGE_VULKAN2_KHR});
    CHECK_XR(xrEnumerateSwapchainImages(
        chains_[e].swapchain, n, &n,
        reinterpret_cast<XrSwapchainImageBaseHeader*>(chains_[e].images.data())));
  }
}

XrSwapchains::~XrSwapchains() {
  for (auto& c : chains_)
    if (c.swapchain) xrDestroySwapchain(c.swapchain);
}

std::uint32_t XrSwapchains::acquireIndex(std::uint32_t eye) {
  Chain& c = chains_[eye];
  std::uint32_t index = 0;
  XrSwapchainImageAcquireInfo acq{XR_TYPE_SWAPCHAIN_IMAGE_ACQUIRE_INFO};
  CHECK_XR(xrAcquireSwapchainImage(c.swapchain, &acq, &index));
  XrSwapchainImageWaitInfo wait{XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO};
  wait.timeout = XR_INFINITE_DURATION;
  CHECK_XR(xrWaitSwapchainImage(c.swapchain, &wait));
  return index;
}

void XrSwapchains::release(std::uint32_t eye) {
  XrSwapchainImageReleaseInfo rel{XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO};
  CHECK_XR(xrReleaseSwapchainImage(chains_[eye].swapchain, &rel));
}

}  // namespace thinvol::app
