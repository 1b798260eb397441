#include "XrProgram.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include <openxr/openxr_reflection.h>

#include "XrCheck.hpp"

namespace thinvol::app {

std::string_view xrResultName(XrResult result) {
  switch (result) {
#define TV_XR_RESULT_CASE(name, value) \
  case name:                           \
    return #name;
    XR_LIST_ENUM_XrResult(TV_XR_RESULT_CASE)
#undef TV_XR_RESULT_CASE
        default : break;
  }
  static thread_local std::string s;
  s = "XrResult(" + std::to_string(int(result)) + ")";
  return s;
}

void throwXrFailure(const char* expr, XrResult result, const char* file, int line) {
  if (result == XR_ERROR_SESSION_LOST || result == XR_ERROR_INSTANCE_LOST) throw XrLost(result);
  throw InternalError(std::string(expr) + " failed with " + std::string(xrResultName(result)) +
                      " at " + file + ":" + std::to_string(line));
}

namespace {

const char* stateName(XrSessionState s) {
  switch (s) {
#define TV_XR_STATE_CASE(name, value) \
  case name:                          \
    return #name;
    XR_LIST_ENUM_XrSessionState(TV_XR_STATE_CASE)
#undef TV_XR_STATE_CASE
        default : return "XR_SESSION_STATE_?";
  }
}

template <class F>
F proc(XrInstance instance, const char* name) {
  PFN_xrVoidFunction f = nullptr;
  CHECK_XR(xrGetInstanceProcAddr(instance, name, &f));
  return reinterpret_cast<F>(f);
}

bool hasExtension(const std::vector<XrExtensionProperties>& exts, const char* name) {
  for (const auto& e : exts)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

// The OpenXR loader writes its own "Error [GENERAL | ...]" lines to stderr
// when no runtime is installed; the user gets one line from us instead (and
// the loader's lines with -v).
class QuietStderr {
 public:
  explicit QuietStderr(bool active) {
    if (!active) return;
    std::fflush(stderr);
    saved_ = dup(2);
    int null = open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) dup2(null, 2);
    if (null >= 0) close(null);
  }
  ~QuietStderr() {
    if (saved_ < 0) return;
    std::fflush(stderr);
    dup2(saved_, 2);
    close(saved_);
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

Error noRuntime(const std::string& what, XrResult r) {
  return Error{ErrorCode::Unsupported, "xr",
               what + " (" + std::string(xrResultName(r)) +
                   "); install an OpenXR runtime or set XR_RUNTIME_JSON"};
}

}  // namespace

Result<std::unique_ptr<XrProgram>> XrProgram::create(bool verbose) {
  std::unique_ptr<XrProgram> p(new XrProgram());
  p->verbose_ = verbose;
  std::uint32_t n = 0;
  XrResult r = XR_SUCCESS;
  {
    QuietStderr quiet(!verbose);
    r = xrEnumerateInstanceExtensionProperties(nullptr, 0, &n, nullptr);
  }
  if (XR_FAILED(r)) return noRuntime("no OpenXR runtime answered", r);
  std::vector<XrExtensionProperties> exts(n, {XR_TYPE_EXTENSION_PROPERTIES});
  CHECK_XR(xrEnumerateInstanceExtensionProperties(nullptr, n, &n, exts.data()));
  if (!hasExtension(exts, XR_KHR_VULKAN_ENABLE2_EXTENSION_NAME))
    return Error{ErrorCode::Unsupported, "xr",
                 "the OpenXR runtime lacks " XR_KHR_VULKAN_ENABLE2_EXTENSION_NAME};
  std::vector<const char*> enabled = {XR_KHR_VULKAN_ENABLE2_EXTENSION_NAME};
  const bool debugUtils = hasExtension(exts, XR_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (debugUtils) enabled.push_back(XR_EXT_DEBUG_UTILS_EXTENSION_NAME);

  XrInstanceCreateInfo info{XR_TYPE_INSTANCE_CREATE_INFO};
  std::strncpy(info.applicationInfo.applicationName, "thinvol", XR_MAX_APPLICATION_NAME_SIZE - 1);
  info.applicationInfo.applicationVersion = 1;
  std::strncpy(info.applicationInfo.engineName, "thinvol", XR_MAX_ENGINE_NAME_SIZE - 1);
  info.applicationInfo.apiVersion = XR_CURRENT_API_VERSION;
  info.enabledExtensionCount = std::uint32_t(enabled.size());
  info.enabledExtensionNames = enabled.data();
  r = xrCreateInstance(&info, &p->instance_);
  if (XR_FAILED(r)) return noRuntime("no OpenXR runtime answered", r);

  if (debugUtils) {
    XrDebugUtilsMessengerCreateInfoEXT m{XR_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    m.messageSeverities = XR_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                          XR_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    m.messageTypes = XR_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                     XR_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     XR_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT |
                     XR_DEBUG_UTILS_MESSAGE_TYPE_CONFORMANCE_BIT_EXT;
    m.userCallback = &XrProgram::debugCallback;
    m.userData = p.get();
    auto create =
        proc<PFN_xrCreateDebugUtilsMessengerEXT>(p->instance_, "xrCreateDebugUtilsMessengerEXT");
    CHECK_XR(create(p->instance_, &m, &p->messenger_));
  }

  XrInstanceProperties props{XR_TYPE_INSTANCE_PROPERTIES};
  CHECK_XR(xrGetInstanceProperties(p->instance_, &props));
  p->runtimeName_ = props.runtimeName;

  XrSystemGetInfo sys{XR_TYPE_SYSTEM_GET_INFO};
  sys.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
  r = xrGetSystem(p->instance_, &sys, &p->system_);
  if (XR_FAILED(r)) return noRuntime("the OpenXR runtime has no head-mounted display", r);
  XrSystemProperties sp{XR_TYPE_SYSTEM_PROPERTIES};
  CHECK_XR(xrGetSystemProperties(p->instance_, p->system_, &sp));
  p->systemName_ = sp.systemName;

  // Opaque if offered (a VR headset), else the runtime's first blend mode.
  CHECK_XR(xrEnumerateEnvironmentBlendModes(p->instance_, p->system_, kViewConfig, 0, &n, nullptr));
  std::vector<XrEnvironmentBlendMode> modes(n);
  CHECK_XR(
      xrEnumerateEnvironmentBlendModes(p->instance_, p->system_, kViewConfig, n, &n, modes.data()));
  CHECK_MSG(!modes.empty(), "the runtime offers no environment blend mode");
  p->blend_ = modes.front();
  for (auto m : modes)
    if (m == XR_ENVIRONMENT_BLEND_MODE_OPAQUE) p->blend_ = m;
  return p;
}

void XrProgram::destroySession() {
  if (stage_) xrDestroySpace(stage_);
  if (local_) xrDestroySpace(local_);
  if (session_) xrDestroySession(session_);
  stage_ = local_ = XR_NULL_HANDLE;
  session_ = XR_NULL_HANDLE;
  running_ = false;
}

XrProgram::~XrProgram() {
  destroySession();
  if (messenger_) {
    auto destroy =
        proc<PFN_xrDestroyDebugUtilsMessengerEXT>(instance_, "xrDestroyDebugUtilsMessengerEXT");
    destroy(messenger_);
  }
  if (instance_) xrDestroyInstance(instance_);
}

XrBool32 XRAPI_CALL XrProgram::debugCallback(XrDebugUtilsMessageSeverityFlagsEXT severity,
                                             XrDebugUtilsMessageTypeFlagsEXT,
                                             const XrDebugUtilsMessengerCallbackDataEXT* data,
                                             void* user) {
  auto* self = static_cast<XrProgram*>(user);
  ++self->debugMessages_;
  std::fprintf(stderr, "openxr %s: %s: %s\n",
               (severity & XR_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning",
               data->functionName ? data->functionName : "", data->message ? data->message : "");
  return XR_FALSE;
}

Result<void> XrProgram::addRendererHooks(gpu::RendererOptions& options) {
  XrGraphicsRequirementsVulkan2KHR req{XR_TYPE_GRAPHICS_REQUIREMENTS_VULKAN2_KHR};
  auto getReq = proc<PFN_xrGetVulkanGraphicsRequirements2KHR>(
      instance_, "xrGetVulkanGraphicsRequirements2KHR");
  CHECK_XR(getReq(instance_, system_, &req));
  // The renderer asks for Vulkan 1.2; compare major.minor only (the patch
  // of an API version means nothing to a runtime).
  const XrVersion ours = XR_MAKE_VERSION(1, 2, 0);
  auto majorMinor = [](XrVersion v) { return v >> 32; };
  if (majorMinor(req.minApiVersionSupported) > majorMinor(ours) ||
      majorMinor(req.maxApiVersionSupported) < majorMinor(ours))
    return Error{ErrorCode::Unsupported, "xr",
                 "the OpenXR runtime supports Vulkan " +
                     std::to_string(XR_VERSION_MAJOR(req.minApiVersionSupported)) + "." +
                     std::to_string(XR_VERSION_MINOR(req.minApiVersionSupported)) + " to " +
                     std::to_string(XR_VERSION_MAJOR(req.maxApiVersionSupported)) + "." +
                     std::to_string(XR_VERSION_MINOR(req.maxApiVersionSupported)) +
                     ", the renderer needs 1.2"};

  options.instance.createHook = [this](const VkInstanceCreateInfo& ci, VkInstance* out) {
    auto create = proc<PFN_xrCreateVulkanInstanceKHR>(instance_, "xrCreateVulkanInstanceKHR");
    XrVulkanInstanceCreateInfoKHR info{XR_TYPE_VULKAN_INSTANCE_CREATE_INFO_KHR};
    info.systemId = system_;
    info.pfnGetInstanceProcAddr = &vkGetInstanceProcAddr;
    info.vulkanCreateInfo = &ci;
    VkResult vr = VK_SUCCESS;
    CHECK_XR(create(instance_, &info, out, &vr));
    if (vr == VK_SUCCESS) vkInstance_ = *out;
    return vr;
  };
  options.device.pickHook = [this](VkInstance vk) {
    auto get = proc<PFN_xrGetVulkanGraphicsDevice2KHR>(instance_, "xrGetVulkanGraphicsDevice2KHR");
    XrVulkanGraphicsDeviceGetInfoKHR info{XR_TYPE_VULKAN_GRAPHICS_DEVICE_GET_INFO_KHR};
    info.systemId = system_;
    info.vulkanInstance = vk;
    VkPhysicalDevice phys = VK_NULL_HANDLE;
    CHECK_XR(get(instance_, &info, &phys));
    return phys;
  };
  options.device.createHook = [this](VkPhysicalDevice phys, const VkDeviceCreateInfo& ci,
                                     VkDevice* out) {
    auto create = proc<PFN_xrCreateVulkanDeviceKHR>(instance_, "xrCreateVulkanDeviceKHR");
    XrVulkanDeviceCreateInfoKHR info{XR_TYPE_VULKAN_DEVICE_CREATE_INFO_KHR};
    info.systemId = system_;
    info.pfnGetInstanceProcAddr = &vkGetInstanceProcAddr;
    info.vulkanPhysicalDevice = phys;
    info.vulkanCreateInfo = &ci;
    VkResult vr = VK_SUCCESS;
    CHECK_XR(create(instance_, &info, out, &vr));
    return vr;
  };
  return {};
}

void XrProgram::createSession(const gpu::Renderer& renderer) {
  const gpu::Device& dev = renderer.device();
  XrGraphicsBindingVulkan2KHR binding{XR_TYPE_GRAPHICS_BINDING_VULKAN2_KHR};
  binding.instance = renderer.instance().handle();
  binding.physicalDevice = dev.physical();
  binding.device = dev.handle();
  binding.queueFamilyIndex = dev.queueFamily();
  binding.queueIndex = 0;
  XrSessionCreateInfo info{XR_TYPE_SESSION_CREATE_INFO};
  info.next = &binding;
  info.systemId = system_;
  CHECK_XR(xrCreateSession(instance_, &info, &session_));

  std::uint32_t n = 0;
  CHECK_XR(xrEnumerateReferenceSpaces(session_, 0, &n, nullptr));
  std::vector<XrReferenceSpaceType> spaces(n);
  CHECK_XR(xrEnumerateReferenceSpaces(session_, n, &n, spaces.data()));
  XrReferenceSpaceCreateInfo s{XR_TYPE_REFERENCE_SPACE_CREATE_INFO};
  s.poseInReferenceSpace.orientation.w = 1.0f;
  s.referenceSpaceType = XR_REFERENCE_SPACE_TYPE_LOCAL;
  CHECK_XR(xrCreateReferenceSpace(session_, &s, &local_));
  for (auto t : spaces)
    if (t == XR_REFERENCE_SPACE_TYPE_STAGE) {
      s.referenceSpaceType = XR_REFERENCE_SPACE_TYPE_STAGE;
      CHECK_XR(xrCreateReferenceSpace(session_, &s, &stage_));
    }
}

std::vector<XrViewConfigurationView> XrProgram::viewConfigurationViews() const {
  std::uint32_t n = 0;
  CHECK_XR(xrEnumerateViewConfigurationViews(instance_, system_, kViewConfig, 0, &n, nullptr));
  std::vector<XrViewConfigurationView> views(n, {XR_TYPE_VIEW_CONFIGURATION_VIEW});
  CHECK_XR(xrEnumerateViewConfigurationViews(instance_, system_, kViewConfig, n, &n, views.data()));
  return views;
}

void XrProgram::requestExit() {
  if (running_ && !lost_)
    CHECK_XR(xrRequestExitSession(session_));
  else
    exit_ = true;
}

void XrProgram::handleStateChange(XrSessionState s) {
  if (verbose_) std::fprintf(stderr, "xr: %s -> %s\n", stateName(state_), stateName(s));
  state_ = s;
  switch (s) {
    case XR_SESSION_STATE_READY: {
      XrSessionBeginInfo begin{XR_TYPE_SESSION_BEGIN_INFO};
      begin.primaryViewConfigurationType = kViewConfig;
      CHECK_XR(xrBeginSession(session_, &begin));
      running_ = true;
      break;
    }
    case XR_SESSION_STATE_STOPPING:
      CHECK_XR(xrEndSession(session_));
      running_ = false;
      break;
    case XR_SESSION_STATE_EXITING:
      exit_ = true;
      break;
    case XR_SESSION_STATE_LOSS_PENDING:
      // The runtime is going away (e.g. the headset was unplugged): save and
      // leave; a new instance could be tried later, this app just exits.
      lost_ = true;
      exit_ = true;
      break;
    default:  // IDLE, SYNCHRONIZED, VISIBLE, FOCUSED: the frame loop reads state()
      break;
  }
}

void XrProgram::pollEvents() {
  for (;;) {
    XrEventDataBuffer ev{XR_TYPE_EVENT_DATA_BUFFER};
    XrResult r = xrPollEvent(instance_, &ev);
    if (r == XR_EVENT_UNAVAILABLE) return;
    CHECK_XR(r);
    switch (ev.type) {
      case XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED: {
        const auto& e = reinterpret_cast<const XrEventDataSessionStateChanged&>(ev);
        if (e.session == session_) handleStateChange(e.state);
        break;
      }
      case XR_TYPE_EVENT_DATA_INSTANCE_LOSS_PENDING:
        lost_ = true;
        exit_ = true;
        break;
      case XR_TYPE_EVENT_DATA_EVENTS_LOST:
        if (verbose_) std::fprintf(stderr, "xr: the runtime dropped events\n");
        break;
      case XR_TYPE_EVENT_DATA_INTERACTION_PROFILE_CHANGED:
        if (verbose_) std::fprintf(stderr, "xr: interaction profile changed\n");
        break;
      default:  // reference space changes: LOCAL is re-read every frame anyway
        break;
    }
  }
}

}  // namespace thinvol::app
