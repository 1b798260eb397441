// Render targets the caller owns: an XR swapchain image (possibly a 2-layer
// array, one layer per eye), a window's swapchain image. The renderer keeps
// rendering into its own RGBA32F target (OffscreenTarget, one layer per
// view) and, in the same submission, writes each view into its external
// image with one small full-screen pass: composited over black (opaque,
// alpha 1; our colours are premultiplied) and, for an _SRGB format,
// pre-decoded so that the hardware's sRGB encode stores byte = round(255 v)
// (v: our display value, the byte a PNG of the same frame holds). UNORM
// formats store round(255 v) directly.
#pragma once

#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

namespace thinvol::gpu {

// One view's destination.
struct ExternalImage {
  VkImage image = VK_NULL_HANDLE;
  // R8G8B8A8 or B8G8R8A8, _UNORM or _SRGB; created with COLOR_ATTACHMENT usage.
  VkFormat format = VK_FORMAT_R8G8B8A8_SRGB;
  int width = 0, height = 0;  // must equal the view's size
  std::uint32_t layer = 0;    // the array layer written (XR: the eye's layer)
  // The layout the image is in when the submission starts (UNDEFINED: its
  // contents are discarded, which is fine: every pixel is written), and the
  // one it is left in (XR: COLOR_ATTACHMENT_OPTIMAL; a window: PRESENT_SRC_KHR).
  VkImageLayout oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImageLayout finalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  // The image was created with TRANSFER_DST usage too: a reused (unchanged)
  // frame is then copied in from the renderer's own 8-bit copy of the view
  // (made by the first reused frame) instead of converted again; on
  // lavapipe the copy costs a twentieth of the conversion pass. Without
  // it every frame runs the pass.
  bool transferDst = false;
};

// Synchronisation with the caller's other GPU work, for the frame's one
// submission: a window waits on its acquire semaphore (at
// COLOR_ATTACHMENT_OUTPUT) and signals the semaphore its present waits on.
// The renderer still waits for the submission to finish before returning
// (frames are synchronous); fence, when given, is signalled by it too.
struct FrameSync {
  std::vector<VkSemaphore> waitSemaphores;
  std::vector<VkPipelineStageFlags> waitStages;  // one per wait semaphore
  std::vector<VkSemaphore> signalSemaphores;
  VkFence fence = VK_NULL_HANDLE;  // unsignalled on entry
};

// Whether format is one ExternalImage accepts.
bool isSupportedExternalFormat(VkFormat format);

}  // namespace thinvol::gpu
