// The OpenXR program (hello_xr's OpenXrProgram, minus the graphics): the
// instance with XR_KHR_vulkan_enable2, the HMD system, the hooks through
// which the renderer creates its Vulkan instance and device as the runtime
// requires, the session, the LOCAL (and STAGE) spaces, the event loop with
// every session state transition, and the frame calls. The eye swapchains
// live in XrSwapchains, the actions in XrInput.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

// openxr_platform.h needs the Vulkan types first.
#include <vulkan/vulkan.h>

#define XR_USE_GRAPHICS_API_VULKAN
#include <openxr/openxr.h>
#include <openxr/openxr_platform.h>

#include "renderer/Renderer.hpp"
#include "scene/Result.hpp"

namespace thinvol::app {

// Exit code of `thinvol xr` when no OpenXR runtime (or no HMD) answers, so
// that the main job can fall back to the desktop window.
constexpr int kExitNoXrRuntime = 3;

class XrProgram {
 public:
  // Unsupported (where "xr") when no runtime or no HMD answers; the message
  // names the XrResult.
  static Result<std::unique_ptr<XrProgram>> create(bool verbose);
  ~XrProgram();
  XrProgram(const XrProgram&) = delete;
  XrProgram& operator=(const XrProgram&) = delete;

  // Hooks for gpu::Renderer::create: the Vulkan instance, physical device
  // and device through the runtime (xrCreateVulkanInstanceKHR,
  // xrGetVulkanGraphicsDevice2KHR, xrCreateVulkanDeviceKHR), after checking
  // xrGetVulkanGraphicsRequirements2KHR against the renderer's Vulkan 1.2.
  Result<void> addRendererHooks(gpu::RendererOptions& options);
  // xrCreateSession on the renderer's device, the reference spaces.
  void createSession(const gpu::Renderer& renderer);

  // Destroys the spaces and the session (before the renderer's Vulkan
  // device goes: the session uses it).
  void destroySession();

  // Drains the event queue; handles every session state (READY → begin,
  // STOPPING → end, EXITING / LOSS_PENDING / instance loss → exit).
  void pollEvents();
  bool running() const { return running_; }  // between xrBeginSession and xrEndSession
  bool exitRequested() const { return exit_; }
  bool lost() const { return lost_; }  // LOSS_PENDING or instance loss
  XrSessionState state() const { return state_; }
  // xrRequestExitSession when running (the session then walks STOPPING →
  // IDLE → EXITING), else an immediate exit.
  void requestExit();

  XrInstance instance() const { return instance_; }
  XrSystemId system() const { return system_; }
  XrSession session() const { return session_; }
  XrSpace localSpace() const { return local_; }
  XrSpace stageSpace() const { return stage_; }  // XR_NULL_HANDLE without STAGE
  XrEnvironmentBlendMode blendMode() const { return blend_; }
  std::string runtimeName() const { return runtimeName_; }
  std::string systemName() const { return systemName_; }
  std::vector<XrViewConfigurationView> viewConfigurationViews() const;
  std::uint32_t validationMessages() const { return debugMessages_; }

  static constexpr XrViewConfigurationType kViewConfig = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;

 private:
  XrProgram() = default;
  static XrBool32 XRAPI_CALL debugCallback(XrDebugUtilsMessageSeverityFlagsEXT severity,
                                           XrDebugUtilsMessageTypeFlagsEXT types,
                                           const XrDebugUtilsMessengerCallbackDataEXT* data,
                                           void* user);
  void handleStateChange(XrSessionState state);

  bool verbose_ = false;
  XrInstance instance_ = XR_NULL_HANDLE;
  XrDebugUtilsMessengerEXT messenger_ = XR_NULL_HANDLE;
  XrSystemId system_ = XR_NULL_SYSTEM_ID;
  XrSession session_ = XR_NULL_HANDLE;
  XrSpace local_ = XR_NULL_HANDLE, stage_ = XR_NULL_HANDLE;
  XrEnvironmentBlendMode blend_ = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
  XrSessionState state_ = XR_SESSION_STATE_UNKNOWN;
  bool running_ = false, exit_ = false, lost_ = false;
  std::string runtimeName_, systemName_;
  std::atomic<std::uint32_t> debugMessages_{0};
  VkInstance vkInstance_ = VK_NULL_HANDLE;
};

}  // namespace thinvol::app
