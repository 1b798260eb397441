#include "renderer/Device.hpp"

#include <algorithm>
#include <cstring>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

const char* toString(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "cpu";
    default:
      return "other";
  }
}

namespace {

std::vector<VkPhysicalDevice> enumerate(VkInstance instance) {
  std::uint32_t n = 0;
  CHECK_VK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
  std::vector<VkPhysicalDevice> devices(n);
  if (n > 0) CHECK_VK(vkEnumeratePhysicalDevices(instance, &n, devices.data()));
  devices.resize(n);
  return devices;
}

using QueueFamilyFilter = std::function<bool(VkPhysicalDevice, std::uint32_t)>;

int graphicsQueueFamily(VkPhysicalDevice pd, const QueueFamilyFilter& filter = {}) {
  std::uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
  for (std::uint32_t i = 0; i < n; ++i)
    if ((families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) && (!filter || filter(pd, i)))
      return int(i);
  return -1;
}

bool hasDeviceExtension(VkPhysicalDevice pd, const char* name) {
  std::uint32_t n = 0;
  CHECK_VK(vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr));
  std::vector<VkExtensionProperties> exts(n);
  CHECK_VK(vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, exts.data()));
  for (const auto& e : exts)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

int typeRank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return 3;
    default:
      return 4;
  }
}

}  // namespace

std::vector<PhysicalDeviceInfo> listPhysicalDevices(VkInstance instance) {
  std::vector<PhysicalDeviceInfo> out;
  auto devices = enumerate(instance);
  for (std::uint32_t i = 0; i < devices.size(); ++i) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(devices[i], &p);
    PhysicalDeviceInfo info;
    info.index = i;
    info.name = p.deviceName;
    info.type = p.deviceType;
    info.apiVersion = p.apiVersion;
    VkPhysicalDeviceFeatures f;
    vkGetPhysicalDeviceFeatures(devices[i], &f);
    // geometryShader: the thin pass reads gl_PrimitiveID in the fragment stage.
    info.usable = p.apiVersion >= VK_API_VERSION_1_2 && graphicsQueueFamily(devices[i]) >= 0 &&
                  f.geometryShader == VK_TRUE;
    out.push_back(info);
  }
  return out;
}

Result<std::unique_ptr<Device>> Device::create(const Instance& instance,
                                               const DeviceOptions& options) {
  auto devices = enumerate(instance.handle());
  auto infos = listPhysicalDevices(instance.handle());
  if (options.queueFamilyFilter)
    for (auto& info : infos)
      info.usable =
          info.usable && graphicsQueueFamily(devices[info.index], options.queueFamilyFilter) >= 0;
  int chosen = -1;
  if (options.pickHook) {
    VkPhysicalDevice wanted = options.pickHook(instance.handle());
    for (std::size_t i = 0; i < devices.size(); ++i)
      if (devices[i] == wanted) chosen = int(i);
    if (chosen < 0 || !infos[chosen].usable)
      return Error{ErrorCode::Unsupported, "vulkan",
                   "the device the XR runtime renders on is not usable (needs Vulkan 1.2, a "
                   "graphics queue and geometryShader)"};
  } else if (options.deviceIndex >= 0) {
    if (options.deviceIndex >= int(infos.size()))
      return badInput("--device", "device " + std::to_string(options.deviceIndex) +
                                      " does not exist (" + std::to_string(infos.size()) +
                                      " Vulkan devices)");
    if (!infos[options.deviceIndex].usable)
      return badInput("--device", "device " + std::to_string(options.deviceIndex) + " (" +
                                      infos[options.deviceIndex].name +
                                      ") lacks Vulkan 1.2, a graphics queue (that can present, for "
                                      "a window) or geometryShader");
    chosen = options.deviceIndex;
  } else {
    for (const auto& info : infos)
      if (info.usable && (chosen < 0 || typeRank(info.type) < typeRank(infos[chosen].type)))
        chosen = int(info.index);
  }
  if (chosen < 0) return Error{ErrorCode::Unsupported, "vulkan", "no device"};

  std::unique_ptr<Device> dev(new Device(instance));
  dev->physical_ = devices[chosen];
  vkGetPhysicalDeviceProperties(dev->physical_, &dev->properties_);
  vkGetPhysicalDeviceMemoryProperties(dev->physical_, &dev->memory_);
  dev->queueFamily_ = std::uint32_t(graphicsQueueFamily(dev->physical_, options.queueFamilyFilter));
  {
    std::uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(dev->physical_, &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    vkGetPhysicalDeviceQueueFamilyProperties(dev->physical_, &n, families.data());
    dev->timestampBits_ = families[dev->queueFamily_].timestampValidBits;
  }

  std::vector<const char*> extensions = options.extensions;
  dev->memoryBudget_ = hasDeviceExtension(dev->physical_, VK_EXT_MEMORY_BUDGET_EXTENSION_NAME);
  if (dev->memoryBudget_) extensions.push_back(VK_EXT_MEMORY_BUDGET_EXTENSION_NAME);

  float priority = 1.0f;
  VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queueInfo.queueFamilyIndex = dev->queueFamily_;
  queueInfo.queueCount = 1;
  queueInfo.pQueuePriorities = &priority;
  // gl_PrimitiveID in a fragment shader (the fold fallback's face normal)
  // needs the Geometry capability, i.e. this feature.
  VkPhysicalDeviceFeatures features{};
  features.geometryShader = VK_TRUE;
  // Multiview (core and mandatory since Vulkan 1.1): both eyes of a stereo
  // frame in one render pass, the shaders picking their view by gl_ViewIndex.
  VkPhysicalDeviceVulkan11Features supported11{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
  VkPhysicalDeviceFeatures2 supported{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  supported.pNext = &supported11;
  vkGetPhysicalDeviceFeatures2(dev->physical_, &supported);
  CHECK_MSG(supported11.multiview == VK_TRUE, "multiview is mandatory in Vulkan 1.1");
  VkPhysicalDeviceVulkan11Features features11{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
  features11.multiview = VK_TRUE;
  // The classical pass's geometry stage under multiview (else its stereo
  // frames take one render pass per eye; ClassicalPass asks the same).
  features11.multiviewGeometryShader = supported11.multiviewGeometryShader;
  // The paged volume's feedback counters are written by fragment shaders
  // (shaders/paged_sampling.glsl); every pass's fragment stage declares them.
  features.fragmentStoresAndAtomics = supported.features.fragmentStoresAndAtomics;
  dev->fragmentStores_ = supported.features.fragmentStoresAndAtomics == VK_TRUE;
  VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  info.pNext = &features11;
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queueInfo;
  info.enabledExtensionCount = std::uint32_t(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  info.pEnabledFeatures = &features;
  CHECK_VK(options.createHook ? options.createHook(dev->physical_, info, &dev->device_)
                              : vkCreateDevice(dev->physical_, &info, nullptr, &dev->device_));
  vkGetDeviceQueue(dev->device_, dev->queueFamily_, 0, &dev->queue_);
  dev->setName(dev->device_, VK_OBJECT_TYPE_DEVICE, "thinvol device");
  dev->setName(dev->queue_, VK_OBJECT_TYPE_QUEUE, "thinvol graphics queue");

  VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  poolInfo.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
  poolInfo.queueFamilyIndex = dev->queueFamily_;
  CHECK_VK(vkCreateCommandPool(dev->device_, &poolInfo, nullptr, &dev->pool_));
  dev->setName(dev->pool_, VK_OBJECT_TYPE_COMMAND_POOL, "thinvol command pool");
  VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  CHECK_VK(vkCreateFence(dev->device_, &fenceInfo, nullptr, &dev->fence_));
  dev->setName(dev->fence_, VK_OBJECT_TYPE_FENCE, "thinvol submit fence");
  return dev;
}

Device::~Device() {
  if (device_ == VK_NULL_HANDLE) return;
  vkDeviceWaitIdle(device_);
  if (fence_) vkDestroyFence(device_, fence_, nullptr);
  if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
  vkDestroyDevice(device_, nullptr);
}

VkDeviceSize Device::deviceLocalBudget() const {
  if (memoryBudget_) {
    VkPhysicalDeviceMemoryBudgetPropertiesEXT budget{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_BUDGET_PROPERTIES_EXT};
    VkPhysicalDeviceMemoryProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_PROPERTIES_2};
    props.pNext = &budget;
    vkGetPhysicalDeviceMemoryProperties2(physical_, &props);
    VkDeviceSize best = 0;
    for (std::uint32_t h = 0; h < memory_.memoryHeapCount; ++h)
      if (memory_.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
        best = std::max(best, budget.heapBudget[h] > budget.heapUsage[h]
                                  ? budget.heapBudget[h] - budget.heapUsage[h]
                                  : VkDeviceSize(0));
    return best;
  }
  VkDeviceSize largest = 0;
  for (std::uint32_t h = 0; h < memory_.memoryHeapCount; ++h)
    if (memory_.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      largest = std::max(largest, memory_.memoryHeaps[h].size);
  return largest / 5 * 4;
}

void Device::submitOnce(const char* name,
                        const std::function<void(VkCommandBuffer)>& record) const {
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = pool_;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  CHECK_VK(vkAllocateCommandBuffers(device_, &alloc, &cmd));
  setName(cmd, VK_OBJECT_TYPE_COMMAND_BUFFER, name);
  struct FreeOnExit {
    VkDevice d;
    VkCommandPool p;
    VkCommandBuffer c;
    ~FreeOnExit() { vkFreeCommandBuffers(d, p, 1, &c); }
  } freeOnExit{device_, pool_, cmd};
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  CHECK_VK(vkBeginCommandBuffer(cmd, &begin));
  record(cmd);
  CHECK_VK(vkEndCommandBuffer(cmd));
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  CHECK_VK(vkResetFences(device_, 1, &fence_));
  CHECK_VK(vkQueueSubmit(queue_, 1, &submit, fence_));
  CHECK_VK(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX));
}

}  // namespace thinvol::gpu
