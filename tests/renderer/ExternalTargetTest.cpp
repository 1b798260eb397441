// External render targets (an XR swapchain image, a window's image): the
// views written into caller-owned R8G8B8A8 / B8G8R8A8 images, UNORM and
// SRGB, single images and a 2-layer array (XR stereo), hold the bytes a PNG
// of the offscreen readback holds (round(255 v), composited over black,
// alpha 255): within one 8-bit step. Semaphores and a caller fence are
// honoured. The validation layer is on and any message fails the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "RendererTestUtil.hpp"
#include "TestPhantoms.hpp"
#include "renderer/GpuImage.hpp"
#include "renderer/Renderer.hpp"
#include "renderer/VulkanCheck.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::gpu {
namespace {

// A caller's image (as an XR runtime or a swapchain would own it) and a
// copy of its bytes back to the host.
struct CallerImage {
  GpuImage image;
  Buffer bytes;
  VkFormat format;
  int width, height, layers;
};

CallerImage makeImage(const Device& device, MemoryAllocator& alloc, VkFormat format, int w, int h,
                      int layers) {
  VkImageCreateInfo info =
      imageInfo(VK_IMAGE_TYPE_2D, format, {std::uint32_t(w), std::uint32_t(h), 1},
                VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                    VK_IMAGE_USAGE_TRANSFER_DST_BIT);  // dst: ExternalImage::transferDst
  info.arrayLayers = std::uint32_t(layers);
  CallerImage c{
      GpuImage::create(device, alloc, info,
                       layers > 1 ? VK_IMAGE_VIEW_TYPE_2D_ARRAY : VK_IMAGE_VIEW_TYPE_2D,
                       "caller image")
          .value(),
      Buffer::create(device, alloc, VkDeviceSize(w) * h * 4 * layers,
                     VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::Readback, "caller image bytes")
          .value(),
      format,
      w,
      h,
      layers};
  return c;
}

// Copies every layer (left by the frame in TRANSFER_SRC_OPTIMAL) to the host.
void readBack(const Device& device, const CallerImage& c) {
  device.submitOnce("caller readback", [&](VkCommandBuffer cmd) {
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, std::uint32_t(c.layers)};
    region.imageExtent = {std::uint32_t(c.width), std::uint32_t(c.height), 1};
    vkCmdCopyImageToBuffer(cmd, c.image.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                           c.bytes.handle(), 1, &region);
    VkBufferMemoryBarrier b{};
    b.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER;
    b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.buffer = c.bytes.handle();
    b.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0,
                         nullptr, 1, &b, 0, nullptr);
  });
}

struct ByteDiff {
  double rmse = 0.0;  // 8-bit units
  int maxAbs = 0;
};

// Layer `layer` of the caller's bytes against the PNG bytes of `img`.
ByteDiff compareBytes(const CallerImage& c, int layer, const ImageRGBA& img) {
  const bool bgra = c.format == VK_FORMAT_B8G8R8A8_UNORM || c.format == VK_FORMAT_B8G8R8A8_SRGB;
  const auto* p = reinterpret_cast<const std::uint8_t*>(c.bytes.mapped()) +
                  std::size_t(layer) * std::size_t(c.width) * c.height * 4;
  ByteDiff d;
  double sum = 0.0;
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    const glm::vec4 v = glm::clamp(img.pixels[i], glm::vec4(0.0f), glm::vec4(1.0f));
    const int want[4] = {int(std::lround(255.0 * v.r)), int(std::lround(255.0 * v.g)),
                         int(std::lround(255.0 * v.b)), 255};  // over black: opaque
    const int got[4] = {bgra ? p[4 * i + 2] : p[4 * i], p[4 * i + 1],
                        bgra ? p[4 * i] : p[4 * i + 2], p[4 * i + 3]};
    for (int k = 0; k < 4; ++k) {
      const int e = std::abs(got[k] - want[k]);
      d.maxAbs = std::max(d.maxAbs, e);
      sum += double(e) * e;
    }
  }
  d.rmse = std::sqrt(sum / double(4 * img.pixels.size()));
  return d;
}

class ExternalTargetTest : public test::ValidatedRendererTest {
 protected:
  void SetUp() override {
    ValidatedRendererTest::SetUp();
    if (!renderer_) return;
    const Phantom& ph = test::cachedPhantom("dome");
    shell_ = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
    ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
    ASSERT_TRUE(renderer_->setShell(shell_).ok());
    glm::dvec3 lo, hi;
    shell_.flatBounds(lo, hi);
    camera_ = Camera::fit(lo, hi, 72, Camera::fitHeight(lo, hi, 72));
    params_.mode = RenderMode::Dvr;
    params_.tfMin = ph.meta.tfMin;
    params_.tfMax = ph.meta.tfMax;
    params_.iso = ph.meta.iso;
  }
  ExternalImage output(const CallerImage& c, std::uint32_t layer) const {
    return ExternalImage{c.image.handle(),
                         c.format,
                         c.width,
                         c.height,
                         layer,
                         VK_IMAGE_LAYOUT_UNDEFINED,
                         VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL};
  }
  Shell shell_;
  Camera camera_;
  RenderParams params_;
};

TEST_F(ExternalTargetTest, EveryFormatHoldsTheOffscreenBytes) {
  MemoryAllocator alloc(renderer_->device());
  for (VkFormat f : {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_B8G8R8A8_UNORM,
                     VK_FORMAT_B8G8R8A8_SRGB}) {
    CallerImage c = makeImage(renderer_->device(), alloc, f, camera_.width, camera_.height, 1);
    const ExternalImage out = output(c, 0);
    renderer_->invalidate();
    auto st = renderer_->renderFrame(Frame{FrameKind::Thin, {camera_}, params_}, {&out, 1});
    ASSERT_TRUE(st.ok()) << st.error().message();
    readBack(renderer_->device(), c);
    const ImageRGBA ref = renderer_->readView(0).value();
    const ByteDiff d = compareBytes(c, 0, ref);
    std::printf("  format %d: rmse %.3f, max %d (8-bit units)\n", int(f), d.rmse, d.maxAbs);
    EXPECT_LE(d.rmse, 1.0) << int(f);
    EXPECT_EQ(d.maxAbs, 0) << int(f);
  }
}

// XR stereo: one 2-layer swapchain image, eye i in layer i, rendered with
// multiview; an unchanged frame is not rendered again but still written.
TEST_F(ExternalTargetTest, StereoArrayImageAndReusedFrame) {
  MemoryAllocator alloc(renderer_->device());
  Camera persp;
  persp.width = 64;
  persp.height = 48;
  persp.target = camera_.target;
  persp.eye = camera_.target + glm::dvec3(0.0, -10.0, 120.0);
  const Frame f{FrameKind::Classical, {persp.shifted(-3.0), persp.shifted(3.0)}, params_};
  CallerImage a = makeImage(renderer_->device(), alloc, VK_FORMAT_R8G8B8A8_SRGB, 64, 48, 2);
  CallerImage b = makeImage(renderer_->device(), alloc, VK_FORMAT_R8G8B8A8_SRGB, 64, 48, 2);
  const ExternalImage outA[2] = {output(a, 0), output(a, 1)};
  const ExternalImage outB[2] = {output(b, 0), output(b, 1)};
  renderer_->invalidate();
  ASSERT_TRUE(renderer_->renderFrame(f, outA).ok());
  const std::uint64_t n = renderer_->rendersIssued();
  auto again = renderer_->renderFrame(f, outB);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->reused);
  EXPECT_EQ(renderer_->rendersIssued(), n);
  readBack(renderer_->device(), a);
  readBack(renderer_->device(), b);
  for (int eye = 0; eye < 2; ++eye) {
    const ImageRGBA ref = renderer_->readView(eye).value();
    for (const CallerImage* c : {&a, &b}) {
      const ByteDiff d = compareBytes(*c, eye, ref);
      EXPECT_LE(d.rmse, 1.0) << "eye " << eye;
      EXPECT_EQ(d.maxAbs, 0) << "eye " << eye;
    }
  }
}

// Reused frames into images with transferDst are copies of the renderer's
// own 8-bit copy of each view (drawn by the first reused frame): the same
// bytes as the conversion pass, and of the frame last rendered, also after
// a new frame replaced the one the copy was made from.
TEST_F(ExternalTargetTest, ReusedFramesCopiedHoldTheLastRender) {
  MemoryAllocator alloc(renderer_->device());
  Camera persp;
  persp.width = 64;
  persp.height = 48;
  persp.target = camera_.target;
  persp.eye = camera_.target + glm::dvec3(0.0, -10.0, 120.0);
  const Frame first{FrameKind::Thin, {persp.shifted(-3.0), persp.shifted(3.0)}, params_};
  Frame second = first;
  second.params.mode = RenderMode::Mip;
  for (VkFormat format : {VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_UNORM}) {
    CallerImage img[3] = {makeImage(renderer_->device(), alloc, format, 64, 48, 2),
                          makeImage(renderer_->device(), alloc, format, 64, 48, 2),
                          makeImage(renderer_->device(), alloc, format, 64, 48, 2)};
    std::vector<ExternalImage> out[3];
    for (int k = 0; k < 3; ++k)
      for (std::uint32_t eye = 0; eye < 2; ++eye) {
        out[k].push_back(output(img[k], eye));
        out[k].back().transferDst = true;
      }
    auto expectFrame = [&](const CallerImage& c, const char* what) {
      readBack(renderer_->device(), c);
      for (int eye = 0; eye < 2; ++eye) {
        const ByteDiff d = compareBytes(c, eye, renderer_->readView(eye).value());
        EXPECT_EQ(d.maxAbs, 0) << what << ", eye " << eye << ", format " << int(format);
      }
    };
    renderer_->invalidate();
    auto st = renderer_->renderFrame(first, out[0]);  // rendered: the pass into img[0]
    ASSERT_TRUE(st.ok() && !st->reused);
    st = renderer_->renderFrame(first, out[1]);  // our copy drawn, then copied
    ASSERT_TRUE(st.ok() && st->reused);
    st = renderer_->renderFrame(first, out[2]);  // copied only
    ASSERT_TRUE(st.ok() && st->reused);
    for (int k = 0; k < 3; ++k) expectFrame(img[k], "first frame");

    // A new frame: the next reused one must not copy the first frame's image.
    st = renderer_->renderFrame(second, out[0]);
    ASSERT_TRUE(st.ok() && !st->reused);
    st = renderer_->renderFrame(second, out[1]);
    ASSERT_TRUE(st.ok() && st->reused);
    expectFrame(img[0], "second frame");
    expectFrame(img[1], "second frame, reused");
    // The two frames differ, so that a stale copy would have been seen.
    readBack(renderer_->device(), img[2]);
    EXPECT_GT(compareBytes(img[2], 0, renderer_->readView(0).value()).maxAbs, 16);
  }
}

// A window's frame: wait on the acquire semaphore, signal the present one;
// a caller fence is signalled when renderFrame returns.
TEST_F(ExternalTargetTest, SemaphoresAndFence) {
  MemoryAllocator alloc(renderer_->device());
  const VkDevice d = renderer_->device().handle();
  VkSemaphoreCreateInfo si{};
  si.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO;
  VkSemaphore acquire = VK_NULL_HANDLE, present = VK_NULL_HANDLE;
  CHECK_VK(vkCreateSemaphore(d, &si, nullptr, &acquire));
  CHECK_VK(vkCreateSemaphore(d, &si, nullptr, &present));
  VkFenceCreateInfo fi{};
  fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  VkFence fence = VK_NULL_HANDLE;
  CHECK_VK(vkCreateFence(d, &fi, nullptr, &fence));
  CallerImage c = makeImage(renderer_->device(), alloc, VK_FORMAT_B8G8R8A8_SRGB, camera_.width,
                            camera_.height, 1);
  const ExternalImage out = output(c, 0);
  const Frame f{FrameKind::Thin, {camera_}, params_};
  // Frame 1 signals `acquire` (standing in for vkAcquireNextImageKHR)...
  FrameSync first;
  first.signalSemaphores = {acquire};
  ASSERT_TRUE(renderer_->renderFrame(f, {&out, 1}, first).ok());
  // ...frame 2 waits on it, signals `present` and the fence.
  FrameSync second;
  second.waitSemaphores = {acquire};
  second.waitStages = {VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT};
  second.signalSemaphores = {present};
  second.fence = fence;
  ASSERT_TRUE(renderer_->renderFrame(f, {&out, 1}, second).ok());
  EXPECT_EQ(vkGetFenceStatus(d, fence), VK_SUCCESS);
  // Consume `present` so both semaphores end unsignalled.
  FrameSync third;
  third.waitSemaphores = {present};
  third.waitStages = {VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT};
  ASSERT_TRUE(renderer_->renderFrame(f, {&out, 1}, third).ok());
  readBack(renderer_->device(), c);
  const ByteDiff diff = compareBytes(c, 0, renderer_->readView(0).value());
  EXPECT_EQ(diff.maxAbs, 0);
  vkDestroyFence(d, fence, nullptr);
  vkDestroySemaphore(d, present, nullptr);
  vkDestroySemaphore(d, acquire, nullptr);
}

TEST_F(ExternalTargetTest, WrongOutputsAreErrors) {
  MemoryAllocator alloc(renderer_->device());
  CallerImage c = makeImage(renderer_->device(), alloc, VK_FORMAT_R8G8B8A8_UNORM, camera_.width,
                            camera_.height, 1);
  ExternalImage out = output(c, 0);
  const Frame f{FrameKind::Thin, {camera_}, params_};
  ExternalImage small = out;
  small.width -= 1;
  EXPECT_FALSE(renderer_->renderFrame(f, {&small, 1}).ok());
  ExternalImage wrong = out;
  wrong.format = VK_FORMAT_R16G16B16A16_SFLOAT;
  EXPECT_FALSE(renderer_->renderFrame(f, {&wrong, 1}).ok());
  const ExternalImage two[2] = {out, out};
  EXPECT_FALSE(renderer_->renderFrame(f, two).ok()) << "one output per view";
}

}  // namespace
}  // namespace thinvol::gpu
