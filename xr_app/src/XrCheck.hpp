// CHECK_XR: an OpenXR call that must succeed. Like CHECK_VK it throws
// thinvol::InternalError with the expression, the XrResult's name and
// file:line — except for the two results that end a session in the normal
// course of things (XR_ERROR_SESSION_LOST, XR_ERROR_INSTANCE_LOST), which
// throw XrLost so the frame loop can save the session and exit cleanly.
#pragma once

#include <string>
#include <string_view>

#include <openxr/openxr.h>

#include "scene/Check.hpp"

namespace thinvol::app {

// "XR_ERROR_RUNTIME_FAILURE", ...; "XrResult(<n>)" for unknown codes.
std::string_view xrResultName(XrResult result);

class XrLost : public std::runtime_error {
 public:
  explicit XrLost(XrResult r) : std::runtime_error(std::string(xrResultName(r))), result(r) {}
  XrResult result;
};

[[noreturn]] void throwXrFailure(const char* expr, XrResult result, const char* file, int line);

}  // namespace thinvol::app

#define CHECK_XR(expr)                                                          \
  do {                                                                          \
    XrResult tv_xr_result_ = (expr);                                            \
    if (XR_FAILED(tv_xr_result_))                                               \
      ::thinvol::app::throwXrFailure(#expr, tv_xr_result_, __FILE__, __LINE__); \
  } while (false)
