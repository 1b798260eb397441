// The GLFW window of `thinvol desktop`: display check, the window, the
// instance extensions and the surface it needs, and the input events the 3-D
// view consumes (buttons and keys as events, so a press and release within
// one frame — a scripted click — is never lost). Dear ImGui's GLFW backend
// chains onto the same callbacks.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "scene/Result.hpp"

struct GLFWwindow;

namespace thinvol::app {

struct InputEvent {
  enum class Kind { Button, Key, Scroll };
  Kind kind = Kind::Button;
  int code = 0;         // GLFW_MOUSE_BUTTON_* or GLFW_KEY_*
  int action = 0;       // GLFW_PRESS, GLFW_RELEASE, GLFW_REPEAT
  int mods = 0;         // GLFW_MOD_*
  double x = 0, y = 0;  // cursor (Button) or offsets (Scroll)
};

class DesktopWindow {
 public:
  // BadInput "no display ..." when neither DISPLAY nor WAYLAND_DISPLAY is set,
  // or GLFW cannot open it, or it has no Vulkan surface support.
  static Result<std::unique_ptr<DesktopWindow>> open(int width, int height,
                                                     const std::string& title);
  // The display checks of open(), without a window; ok() is the main job's
  // "a display exists".
  static Result<void> checkDisplay();
  ~DesktopWindow();
  DesktopWindow(const DesktopWindow&) = delete;
  DesktopWindow& operator=(const DesktopWindow&) = delete;

  GLFWwindow* handle() const { return window_; }
  // The instance extensions a surface needs (VK_KHR_surface + the platform's).
  std::vector<const char*> instanceExtensions() const;
  VkResult createSurface(VkInstance instance, VkSurfaceKHR* surface) const;

  bool shouldClose() const;
  void requestClose();
  void framebufferSize(int& width, int& height) const;
  // Framebuffer pixels, as of the last event processed: X11's
  // glfwGetCursorPos asks the server for the pointer *now*, which is ahead
  // of the events still queued (a release would land where the pointer went
  // next), so the position is tracked from the motion events instead.
  void cursor(double& x, double& y) const;
  bool buttonDown(int button) const;
  // Poll (busy) or wait up to timeoutS for events; appends to events().
  void pollEvents(double timeoutS);
  std::vector<InputEvent> takeEvents();

 private:
  DesktopWindow() = default;
  static void onButton(GLFWwindow* w, int button, int action, int mods);
  static void onKey(GLFWwindow* w, int key, int scancode, int action, int mods);
  static void onScroll(GLFWwindow* w, double dx, double dy);
  static void onCursor(GLFWwindow* w, double x, double y);
  static void onEnter(GLFWwindow* w, int entered);
  GLFWwindow* window_ = nullptr;
  std::vector<InputEvent> events_;
  double cursorX_ = -1.0, cursorY_ = -1.0;  // window coordinates
};

}  // namespace thinvol::app
