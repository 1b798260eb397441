#include "renderer/Instance.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

bool validationRequested() {
  const char* env = std::getenv("THINVOL_VALIDATION");
  if (env && *env) return std::strcmp(env, "0") != 0;
#ifdef NDEBUG
  return false;
#else
  return true;
#endif
}

namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                         VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                         const VkDebugUtilsMessengerCallbackDataEXT* data,
                                         void* user) {
  auto* log = static_cast<ValidationLog*>(user);
  bool error = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  if (error)
    ++log->errors;
  else
    ++log->warnings;
  const char* text = data && data->pMessage ? data->pMessage : "(no message)";
  std::fprintf(stderr, "vulkan %s: %s\n", error ? "error" : "warning", text);
  std::lock_guard<std::mutex> lock(log->mutex);
  if (log->messages.size() < 32) log->messages.emplace_back(text);
  return VK_FALSE;  // never abort the call: the counters fail the test instead
}

bool hasLayer(const char* name) {
  std::uint32_t n = 0;
  if (vkEnumerateInstanceLayerProperties(&n, nullptr) != VK_SUCCESS) return false;
  std::vector<VkLayerProperties> layers(n);
  if (vkEnumerateInstanceLayerProperties(&n, layers.data()) != VK_SUCCESS) return false;
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

bool hasExtension(const char* name) {
  std::uint32_t n = 0;
  if (vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr) != VK_SUCCESS) return false;
  std::vector<VkExtensionProperties> exts(n);
  if (vkEnumerateInstanceExtensionProperties(nullptr, &n, exts.data()) != VK_SUCCESS) return false;
  for (const auto& e : exts)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

}  // namespace

Result<std::unique_ptr<Instance>> Instance::create(const InstanceOptions& options) {
  std::uint32_t apiVersion = 0;
  if (vkEnumerateInstanceVersion(&apiVersion) != VK_SUCCESS || apiVersion < VK_API_VERSION_1_2)
    return Error{ErrorCode::Unsupported, "vulkan", "no Vulkan 1.2 loader"};

  std::unique_ptr<Instance> inst(new Instance());
  const char* kValidation = "VK_LAYER_KHRONOS_validation";
  std::vector<const char*> layers;
  if (options.validation) {
    if (hasLayer(kValidation)) {
      layers.push_back(kValidation);
      inst->validation_ = true;
    } else {
      std::fprintf(stderr, "warning: vulkan: %s is not installed; running without validation\n",
                   kValidation);
    }
  }
  std::vector<const char*> extensions = options.extensions;
  bool debugUtils = hasExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (debugUtils) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "thinvol";
  app.applicationVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
  app.pEngineName = "thinvol";
  app.apiVersion = VK_API_VERSION_1_2;

  // Chained into the create info as well, so that vkCreateInstance and
  // vkDestroyInstance themselves are checked.
  VkDebugUtilsMessengerCreateInfoEXT messengerInfo{
      VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  messengerInfo.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                  VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                              VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messengerInfo.pfnUserCallback = onMessage;
  messengerInfo.pUserData = inst->log_.get();

  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  info.enabledLayerCount = std::uint32_t(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = std::uint32_t(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  if (debugUtils && inst->validation_) info.pNext = &messengerInfo;

  VkResult r = options.createHook ? options.createHook(info, &inst->instance_)
                                  : vkCreateInstance(&info, nullptr, &inst->instance_);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
    return Error{ErrorCode::Unsupported, "vulkan",
                 std::string("no instance (") + std::string(resultName(r)) + ")"};
  CHECK_VK(r);

  if (debugUtils) {
    inst->setName_ = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
        vkGetInstanceProcAddr(inst->instance_, "vkSetDebugUtilsObjectNameEXT"));
    if (inst->validation_) {
      auto createMessenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(inst->instance_, "vkCreateDebugUtilsMessengerEXT"));
      CHECK(createMessenger != nullptr);
      CHECK_VK(createMessenger(inst->instance_, &messengerInfo, nullptr, &inst->messenger_));
    }
  }
  return inst;
}

Instance::~Instance() {
  if (messenger_ != VK_NULL_HANDLE) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_ != VK_NULL_HANDLE) vkDestroyInstance(instance_, nullptr);
}

std::vector<std::string> Instance::messages() const {
  std::lock_guard<std::mutex> lock(log_->mutex);
  return log_->messages;
}

void Instance::setObjectName(VkDevice device, VkObjectType type, std::uint64_t handle,
                             const char* name) const {
  if (!setName_ || handle == 0) return;
  VkDebugUtilsObjectNameInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
  info.objectType = type;
  info.objectHandle = handle;
  info.pObjectName = name;
  CHECK_VK(setName_(device, &info));
}

}  // namespace thinvol::gpu
