// Physical device selection and the logical device with one graphics queue,
// its command pool and a one-shot submit helper: the single command/queue
// scheme shared by the headless, window and XR targets.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/DeviceHandle.hpp"
#include "renderer/Instance.hpp"
#include "scene/Result.hpp"

namespace thinvol::gpu {

struct PhysicalDeviceInfo {
  std::uint32_t index = 0;  // enumeration order, what --device takes
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  std::uint32_t apiVersion = 0;
  bool usable = false;  // Vulkan 1.2, a graphics queue, the geometryShader feature
};
std::vector<PhysicalDeviceInfo> listPhysicalDevices(VkInstance instance);
const char* toString(VkPhysicalDeviceType type);  // "discrete", "integrated", "cpu", ...

struct DeviceOptions {
  int deviceIndex = -1;  // -1: prefer discrete, then integrated, virtual, CPU (lavapipe)
  std::vector<const char*> extensions;  // extra (VK_KHR_swapchain for a window)
  // Creates the device instead of vkCreateDevice (XR_KHR_vulkan_enable2).
  std::function<VkResult(VkPhysicalDevice, const VkDeviceCreateInfo&, VkDevice*)> createHook;
  // An extra requirement on the graphics queue family (a window: that it can
  // present to the window's surface). A device without such a family is not
  // usable. Empty: any graphics family.
  std::function<bool(VkPhysicalDevice, std::uint32_t family)> queueFamilyFilter;
  // Names the physical device to use instead of the choice above: an OpenXR
  // runtime renders on the device xrGetVulkanGraphicsDevice2KHR returns.
  // Unsupported when the hook's device is not usable.
  std::function<VkPhysicalDevice(VkInstance)> pickHook;
};

class Device {
 public:
  // Unsupported "no device" when no usable device exists; BadInput for a
  // deviceIndex out of range or unusable.
  static Result<std::unique_ptr<Device>> create(const Instance& instance,
                                                const DeviceOptions& options = {});
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  VkDevice handle() const { return device_; }
  VkPhysicalDevice physical() const { return physical_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queueFamily() const { return queueFamily_; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  const VkPhysicalDeviceMemoryProperties& memoryProperties() const { return memory_; }
  const Instance& instance() const { return instance_; }
  std::uint32_t timestampValidBits() const { return timestampBits_; }
  // fragmentStoresAndAtomics (enabled when supported): the paged volume's
  // feedback counters.
  bool fragmentStores() const { return fragmentStores_; }

  // Device-local memory this process may still use: the VK_EXT_memory_budget
  // figure when available, else 80% of the largest device-local heap.
  VkDeviceSize deviceLocalBudget() const;

  // A debug name on an object (style: every Vulkan object is named, but for
  // descriptor sets: lavapipe 22.3 never frees the name of a set freed with
  // its pool, a leak LeakSanitizer reports at every exit).
  template <class T>
  void setName(T handle, VkObjectType type, const std::string& name) const {
    instance_.setObjectName(device_, type, std::uint64_t(reinterpret_cast<std::uintptr_t>(handle)),
                            name.c_str());
  }

  // Records into a fresh primary command buffer, submits it and waits.
  void submitOnce(const char* name, const std::function<void(VkCommandBuffer)>& record) const;

 private:
  explicit Device(const Instance& instance) : instance_(instance) {}
  const Instance& instance_;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t queueFamily_ = 0;
  std::uint32_t timestampBits_ = 0;
  bool memoryBudget_ = false;
  bool fragmentStores_ = false;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
};

}  // namespace thinvol::gpu
