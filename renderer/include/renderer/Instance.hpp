// The Vulkan instance: validation layer and a debug-utils messenger that
// counts what the layer reports (tests assert zero), and the loader of the
// VK_EXT_debug_utils entry points used to name every object.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "scene/Result.hpp"

namespace thinvol::gpu {

// True in debug builds, or when THINVOL_VALIDATION=1 (THINVOL_VALIDATION=0
// turns it off in a debug build).
bool validationRequested();

struct InstanceOptions {
  bool validation = validationRequested();
  std::vector<const char*> extensions;  // extra (a window's surface extensions)
  // Creates the instance instead of vkCreateInstance: XR_KHR_vulkan_enable2
  // wants to (xrCreateVulkanInstanceKHR). The renderer never sees OpenXR.
  std::function<VkResult(const VkInstanceCreateInfo&, VkInstance*)> createHook;
};

// What the messenger saw, shared with its callback (stable address).
struct ValidationLog {
  std::atomic<std::uint32_t> warnings{0}, errors{0};
  std::mutex mutex;
  std::vector<std::string> messages;  // the first few, for test output
};

class Instance {
 public:
  // Fails (BadInput-free: Unsupported) when no Vulkan loader/driver answers.
  static Result<std::unique_ptr<Instance>> create(const InstanceOptions& options = {});
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  VkInstance handle() const { return instance_; }
  bool validationEnabled() const { return validation_; }
  bool debugUtilsEnabled() const { return setName_ != nullptr; }
  std::uint32_t warningCount() const { return log_->warnings; }
  std::uint32_t errorCount() const { return log_->errors; }
  std::vector<std::string> messages() const;

  // vkSetDebugUtilsObjectNameEXT, or a no-op without VK_EXT_debug_utils.
  void setObjectName(VkDevice device, VkObjectType type, std::uint64_t handle,
                     const char* name) const;

 private:
  Instance() = default;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  bool validation_ = false;
  std::unique_ptr<ValidationLog> log_ = std::make_unique<ValidationLog>();
  PFN_vkSetDebugUtilsObjectNameEXT setName_ = nullptr;
};

}  // namespace thinvol::gpu
