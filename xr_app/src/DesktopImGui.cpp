#include "DesktopImGui.hpp"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::app {

namespace {

void checkVk(VkResult r) {
  CHECK_VK(r);
}

}  // namespace

DesktopImGui::DesktopImGui(const DesktopWindow& window, const gpu::Device& device,
                           const DesktopSwapchain& swapchain)
    : device_(device) {
  // The backend needs one combined image sampler (the font atlas).
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4};
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pi.maxSets = 4;
  pi.poolSizeCount = 1;
  pi.pPoolSizes = &size;
  CHECK_VK(vkCreateDescriptorPool(device.handle(), &pi, nullptr, &pool_));
  device.setName(pool_, VK_OBJECT_TYPE_DESCRIPTOR_POOL, "imgui descriptor pool");

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini in the user's folder
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForVulkan(window.handle(), true);
  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = device.instance().handle();
  info.PhysicalDevice = device.physical();
  info.Device = device.handle();
  info.QueueFamily = device.queueFamily();
  info.Queue = device.queue();
  info.DescriptorPool = pool_;
  info.Subpass = 0;
  info.MinImageCount = swapchain.minImageCount();
  info.ImageCount = std::max(swapchain.imageCount(), swapchain.minImageCount());
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = checkVk;
  CHECK(ImGui_ImplVulkan_Init(&info, swapchain.renderPass()));
  device.submitOnce("imgui fonts",
                    [](VkCommandBuffer cmd) { CHECK(ImGui_ImplVulkan_CreateFontsTexture(cmd)); });
  ImGui_ImplVulkan_DestroyFontUploadObjects();
}

DesktopImGui::~DesktopImGui() {
  vkDeviceWaitIdle(device_.handle());
  ImGui_ImplVulkan_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  vkDestroyDescriptorPool(device_.handle(), pool_, nullptr);
}

void DesktopImGui::setMinImageCount(std::uint32_t n) {
  ImGui_ImplVulkan_SetMinImageCount(n);
}

void DesktopImGui::newFrame() {
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void DesktopImGui::render(VkCommandBuffer cmd, VkRenderPass pass, VkFramebuffer framebuffer,
                          VkExtent2D extent, VkRect2D clear) {
  ImGui::Render();
  VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  bi.renderPass = pass;
  bi.framebuffer = framebuffer;
  bi.renderArea.extent = extent;
  vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
  if (clear.extent.width > 0 && clear.extent.height > 0) {
    VkClearAttachment a{VK_IMAGE_ASPECT_COLOR_BIT, 0, {}};
    a.clearValue.color.float32[3] = 1.0f;
    VkClearRect r{clear, 0, 1};
    vkCmdClearAttachments(cmd, 1, &a, 1, &r);
  }
  ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
  vkCmdEndRenderPass(cmd);
}

}  // namespace thinvol::app
