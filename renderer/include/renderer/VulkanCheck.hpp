// CHECK_VK: a Vulkan call that must succeed (a programming or environment
// error otherwise). Throws thinvol::InternalError with the expression, the
// VkResult's name and file:line, on in release builds too (style: hello_xr's
// check.h). Expected failures (no device, volume too large) are Result<T>s.
#pragma once

#include <string_view>

#include <vulkan/vulkan.h>

#include "scene/Check.hpp"

namespace thinvol::gpu {

// "VK_ERROR_OUT_OF_DEVICE_MEMORY", ...; "VkResult(<n>)" for unknown codes.
std::string_view resultName(VkResult result);

[[noreturn]] void throwVkFailure(const char* expr, VkResult result, const char* file, int line);

}  // namespace thinvol::gpu

#define CHECK_VK(expr)                                                          \
  do {                                                                          \
    VkResult tv_vk_result_ = (expr);                                            \
    if (tv_vk_result_ != VK_SUCCESS)                                            \
      ::thinvol::gpu::throwVkFailure(#expr, tv_vk_result_, __FILE__, __LINE__); \
  } while (false)
