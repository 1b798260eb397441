#include "XrTablet.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>

#include "XrEyeUpload.hpp"
#include "interaction/Pointer.hpp"
#include "renderer/VulkanCheck.hpp"

namespace thinvol::app {

namespace {

void checkVk(VkResult r) {
  CHECK_VK(r);
}

float srgbToLinear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

XrPosef toXr(const EyePose& p) {
  XrPosef x;
  x.orientation = {float(p.orientation.x), float(p.orientation.y), float(p.orientation.z),
                   float(p.orientation.w)};
  x.position = {float(p.position.x), float(p.position.y), float(p.position.z)};
  return x;
}

}  // namespace

EyePose XrTabletGeometry::pose(const EyePose& grip) {
  EyePose p;
  const glm::dquat tilt = glm::angleAxis(glm::radians(-40.0), glm::dvec3(1, 0, 0));
  p.orientation = grip.orientation * tilt;
  p.position = grip.position + grip.orientation * glm::dvec3(0.0, 0.12, -0.05);
  return p;
}

std::optional<glm::dvec2> XrTabletGeometry::hit(const EyePose& tablet, const glm::dvec3& origin,
                                                const glm::dvec3& direction) {
  // The ray in the quad's frame (its plane z = 0).
  const glm::dquat inv = glm::inverse(tablet.orientation);
  const auto hit = interaction::hitPlaneZ0({inv * (origin - tablet.position), inv * direction});
  if (!hit) return std::nullopt;
  const glm::dvec3& p = *hit;
  const glm::dvec2 px((p.x / kWidthM + 0.5) * kPixelsX, (0.5 - p.y / kHeightM) * kPixelsY);
  if (px.x < 0.0 || px.y < 0.0 || px.x >= kPixelsX || px.y >= kPixelsY) return std::nullopt;
  return px;
}

XrTablet::XrTablet(const XrProgram& program, const gpu::Device& device)
    : program_(program),
      device_(device),
      swapchain_(program, 1, XrTabletGeometry::kPixelsX, XrTabletGeometry::kPixelsY) {
  createTargets();
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4};
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pi.maxSets = 4;
  pi.poolSizeCount = 1;
  pi.pPoolSizes = &size;
  CHECK_VK(vkCreateDescriptorPool(device.handle(), &pi, nullptr, &pool_));
  device.setName(pool_, VK_OBJECT_TYPE_DESCRIPTOR_POOL, "xr tablet imgui pool");

  // A context of its own (the mirror window has none; a desktop one would
  // not be disturbed).
  ImGuiContext* previous = ImGui::GetCurrentContext();
  context_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(context_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.DisplaySize = ImVec2(float(XrTabletGeometry::kPixelsX), float(XrTabletGeometry::kPixelsY));
  ImGui::StyleColorsDark();
  ImGuiStyle& style = ImGui::GetStyle();
  style.Colors[ImGuiCol_WindowBg].w = 1.0f;  // an opaque card
  // ImGui's colours are display values; an _SRGB target encodes what the
  // shader writes, so hand it linear ones.
  if (eyeFormatIsSrgb(swapchain_.format()))
    for (ImVec4& c : style.Colors)
      c = ImVec4(srgbToLinear(c.x), srgbToLinear(c.y), srgbToLinear(c.z), c.w);
  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = device.instance().handle();
  info.PhysicalDevice = device.physical();
  info.Device = device.handle();
  info.QueueFamily = device.queueFamily();
  info.Queue = device.queue();
  info.DescriptorPool = pool_;
  info.Subpass = 0;
  info.MinImageCount = 2;
  info.ImageCount = std::max(2u, swapchain_.imageCount(0));
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = checkVk;
  CHECK(ImGui_ImplVulkan_Init(&info, pass_));
  device.submitOnce("xr tablet fonts",
                    [](VkCommandBuffer cmd) { CHECK(ImGui_ImplVulkan_CreateFontsTexture(cmd)); });
  ImGui_ImplVulkan_DestroyFontUploadObjects();
  ImGui::SetCurrentContext(previous);
}

XrTablet::~XrTablet() {
  VkDevice dev = device_.handle();
  vkDeviceWaitIdle(dev);
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(context_);
  ImGui_ImplVulkan_Shutdown();
  ImGui::DestroyContext(context_);
  ImGui::SetCurrentContext(previous == context_ ? nullptr : previous);
  for (VkFramebuffer f : framebuffers_) vkDestroyFramebuffer(dev, f, nullptr);
  for (VkImageView v : views_) vkDestroyImageView(dev, v, nullptr);
  vkDestroyRenderPass(dev, pass_, nullptr);
  vkDestroyDescriptorPool(dev, pool_, nullptr);
}

void XrTablet::createTargets() {
  VkDevice dev = device_.handle();
  VkAttachmentDescription colour{};
  colour.format = swapchain_.format();
  colour.samples = VK_SAMPLE_COUNT_1_BIT;
  colour.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  colour.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  colour.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  colour.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  colour.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  colour.finalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;  // as OpenXR wants it back
  VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = 1;
  sub.pColorAttachments = &ref;
  VkSubpassDependency dep{};
  dep.srcSubpass = VK_SUBPASS_EXTERNAL;
  dep.dstSubpass = 0;
  dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  rp.attachmentCount = 1;
  rp.pAttachments = &colour;
  rp.subpassCount = 1;
  rp.pSubpasses = &sub;
  rp.dependencyCount = 1;
  rp.pDependencies = &dep;
  CHECK_VK(vkCreateRenderPass(dev, &rp, nullptr, &pass_));
  device_.setName(pass_, VK_OBJECT_TYPE_RENDER_PASS, "xr tablet pass");
  for (std::uint32_t i = 0; i < swapchain_.imageCount(0); ++i) {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = swapchain_.image(0, i);
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = swapchain_.format();
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView view = VK_NULL_HANDLE;
    CHECK_VK(vkCreateImageView(dev, &vi, nullptr, &view));
    views_.push_back(view);
    VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fi.renderPass = pass_;
    fi.attachmentCount = 1;
    fi.pAttachments = &view;
    fi.width = std::uint32_t(XrTabletGeometry::kPixelsX);
    fi.height = std::uint32_t(XrTabletGeometry::kPixelsY);
    fi.layers = 1;
    VkFramebuffer fb = VK_NULL_HANDLE;
    CHECK_VK(vkCreateFramebuffer(dev, &fi, nullptr, &fb));
    framebuffers_.push_back(fb);
  }
}

void XrTablet::takePointer(XrInputState& in) {
  mouse_.reset();
  if (in.leftGrip.valid && in.rightAim.valid) {
    const EyePose tablet = XrTabletGeometry::pose(in.leftGrip.pose);
    const glm::dvec3 d = glm::normalize(in.rightAim.pose.orientation * glm::dvec3(0, 0, -1));
    mouse_ = XrTabletGeometry::hit(tablet, in.rightAim.pose.position, d);
  }
  // A press belongs to the tablet if it began there, until it is released.
  const bool down = in.trigger > 0.5f;
  if (!down) captured_ = false;
  if (down && !button_ && mouse_) captured_ = true;
  button_ = down && (captured_ || mouse_.has_value());
  if (mouse_ || captured_) in.trigger = 0.0f;
}

PanelActions XrTablet::draw(PanelState& state, double dt) {
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(context_);
  ImGuiIO& io = ImGui::GetIO();
  io.DeltaTime = float(std::clamp(dt, 1e-4, 1.0));
  io.MousePos = mouse_ ? ImVec2(float(mouse_->x), float(mouse_->y)) : ImVec2(-FLT_MAX, -FLT_MAX);
  io.MouseDown[0] = button_ && mouse_.has_value();
  ImGui_ImplVulkan_NewFrame();
  ImGui::NewFrame();
  const PanelActions a = panel_.draw(state, 0.0f, 0.0f, float(XrTabletGeometry::kPixelsX),
                                     float(XrTabletGeometry::kPixelsY));
  ImGui::Render();
  const std::uint32_t index = swapchain_.acquireIndex(0);
  device_.submitOnce("xr tablet", [&](VkCommandBuffer cmd) {
    VkClearValue clear{};
    clear.color = {{0.02f, 0.02f, 0.03f, 1.0f}};
    VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    bi.renderPass = pass_;
    bi.framebuffer = framebuffers_[index];
    bi.renderArea.extent = {std::uint32_t(XrTabletGeometry::kPixelsX),
                            std::uint32_t(XrTabletGeometry::kPixelsY)};
    bi.clearValueCount = 1;
    bi.pClearValues = &clear;
    vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
    vkCmdEndRenderPass(cmd);
  });
  swapchain_.release(0);
  ImGui::SetCurrentContext(previous);
  return a;
}

XrCompositionLayerBaseHeader* XrTablet::layer(const XrHandPose& leftGrip) {
  quad_ = {XR_TYPE_COMPOSITION_LAYER_QUAD};
  quad_.space = program_.localSpace();
  quad_.eyeVisibility = XR_EYE_VISIBILITY_BOTH;
  quad_.subImage.swapchain = swapchain_.handle(0);
  quad_.subImage.imageRect = {{0, 0}, {XrTabletGeometry::kPixelsX, XrTabletGeometry::kPixelsY}};
  quad_.pose = toXr(XrTabletGeometry::pose(leftGrip.pose));
  quad_.size = {float(XrTabletGeometry::kWidthM), float(XrTabletGeometry::kHeightM)};
  return reinterpret_cast<XrCompositionLayerBaseHeader*>(&quad_);
}

}  // namespace thinvol::app
