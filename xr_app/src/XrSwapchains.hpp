// One swapchain per eye (8-bit colour, sRGB preferred: see XrEyeUpload) and
// their Vulkan images; acquire / wait / release around each eye's upload.
#pragma once

#include <cstdint>
#include <vector>

#include "XrProgram.hpp"

namespace thinvol::app {

class XrSwapchains {
 public:
  // width/height: the eye image size (each eye the same).
  XrSwapchains(const XrProgram& program, std::uint32_t eyes, int width, int height);
  ~XrSwapchains();
  XrSwapchains(const XrSwapchains&) = delete;
  XrSwapchains& operator=(const XrSwapchains&) = delete;

  std::uint32_t eyes() const { return std::uint32_t(chains_.size()); }
  int width() const { return width_; }
  int height() const { return height_; }
  VkFormat format() const { return format_; }
  XrSwapchain handle(std::uint32_t eye) const { return chains_[eye].swapchain; }

  // Acquires and waits for the eye's next image; release() hands it back.
  VkImage acquire(std::uint32_t eye) { return image(eye, acquireIndex(eye)); }
  // The same, as the index into the swapchain's images.
  std::uint32_t acquireIndex(std::uint32_t eye);
  std::uint32_t imageCount(std::uint32_t eye) const {
    return std::uint32_t(chains_[eye].images.size());
  }
  VkImage image(std::uint32_t eye, std::uint32_t index) const {
    return chains_[eye].images[index].image;
  }
  void release(std::uint32_t eye);

 private:
  struct Chain {
    XrSwapchain swapchain = XR_NULL_HANDLE;
    std::vector<XrSwapchainImageVulkan2KHR> images;
  };
  std::vector<Chain> chains_;
  int width_ = 0, height_ = 0;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
};

}  // namespace thinvol::app
