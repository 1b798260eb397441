#include "DesktopWindow.hpp"

#include <cstdlib>
#include <memory>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

namespace thinvol::app {

namespace {

std::string glfwLastError() {
  const char* text = nullptr;
  glfwGetError(&text);
  return text ? text : "unknown GLFW error";
}

bool displaySet() {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (x && *x) || (w && *w);
}

// GLFW reports errors through glfwGetError; no callback printing to stderr.
bool initGlfw() {
  static bool ok = [] {
    glfwSetErrorCallback(nullptr);
    return glfwInit() == GLFW_TRUE;
  }();
  return ok;
}

DesktopWindow* self(GLFWwindow* w) {
  return static_cast<DesktopWindow*>(glfwGetWindowUserPointer(w));
}

}  // namespace

Result<void> DesktopWindow::checkDisplay() {
  if (!displaySet())
    return badInput("desktop", "no display (neither DISPLAY nor WAYLAND_DISPLAY is set)");
  if (!initGlfw()) return badInput("desktop", "cannot open the display: " + glfwLastError());
  if (glfwVulkanSupported() != GLFW_TRUE)
    return badInput("desktop", "the display has no Vulkan surface support");
  return {};
}

Result<std::unique_ptr<DesktopWindow>> DesktopWindow::open(int width, int height,
                                                           const std::string& title) {
  TV_TRY(checkDisplay());
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  std::unique_ptr<DesktopWindow> win(new DesktopWindow());
  win->window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!win->window_) return badInput("desktop", "cannot create a window: " + glfwLastError());
  glfwSetWindowUserPointer(win->window_, win.get());
  // Set before ImGui's backend installs its own: it calls these as "previous".
  glfwSetMouseButtonCallback(win->window_, onButton);
  glfwSetKeyCallback(win->window_, onKey);
  glfwSetScrollCallback(win->window_, onScroll);
  glfwSetCursorPosCallback(win->window_, onCursor);
  glfwSetCursorEnterCallback(win->window_, onEnter);
  glfwGetCursorPos(win->window_, &win->cursorX_, &win->cursorY_);
  return win;
}

DesktopWindow::~DesktopWindow() {
  if (window_) glfwDestroyWindow(window_);
}

std::vector<const char*> DesktopWindow::instanceExtensions() const {
  std::uint32_t n = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&n);
  return std::vector<const char*>(names, names + n);
}

VkResult DesktopWindow::createSurface(VkInstance instance, VkSurfaceKHR* surface) const {
  return glfwCreateWindowSurface(instance, window_, nullptr, surface);
}

bool DesktopWindow::shouldClose() const {
  return glfwWindowShouldClose(window_) == GLFW_TRUE;
}
void DesktopWindow::requestClose() {
  glfwSetWindowShouldClose(window_, GLFW_TRUE);
}
void DesktopWindow::framebufferSize(int& width, int& height) const {
  glfwGetFramebufferSize(window_, &width, &height);
}
void DesktopWindow::cursor(double& x, double& y) const {
  x = cursorX_;
  y = cursorY_;
  // Cursor positions are in screen coordinates; the view is in pixels.
  int ww = 0, wh = 0, fw = 0, fh = 0;
  glfwGetWindowSize(window_, &ww, &wh);
  glfwGetFramebufferSize(window_, &fw, &fh);
  if (ww > 0 && wh > 0) {
    x *= double(fw) / ww;
    y *= double(fh) / wh;
  }
}
bool DesktopWindow::buttonDown(int button) const {
  return glfwGetMouseButton(window_, button) == GLFW_PRESS;
}
void DesktopWindow::pollEvents(double timeoutS) {
  if (timeoutS > 0.0)
    glfwWaitEventsTimeout(timeoutS);
  else
    glfwPollEvents();
}
std::vector<InputEvent> DesktopWindow::takeEvents() {
  std::vector<InputEvent> out;
  out.swap(events_);
  return out;
}

void DesktopWindow::onButton(GLFWwindow* w, int button, int action, int mods) {
  InputEvent e{InputEvent::Kind::Button, button, action, mods};
  self(w)->cursor(e.x, e.y);
  self(w)->events_.push_back(e);
}
void DesktopWindow::onCursor(GLFWwindow* w, double x, double y) {
  self(w)->cursorX_ = x;
  self(w)->cursorY_ = y;
}
void DesktopWindow::onEnter(GLFWwindow* w, int entered) {
  // Outside the window (and no button held, which would grab the pointer):
  // no cursor over the view.
  if (!entered) self(w)->cursorX_ = self(w)->cursorY_ = -1.0;
}
void DesktopWindow::onKey(GLFWwindow* w, int key, int /*scancode*/, int action, int mods) {
  self(w)->events_.push_back(InputEvent{InputEvent::Kind::Key, key, action, mods});
}
void DesktopWindow::onScroll(GLFWwindow* w, double dx, double dy) {
  InputEvent e{InputEvent::Kind::Scroll};
  e.x = dx;
  e.y = dy;
  self(w)->events_.push_back(e);
}

}  // namespace thinvol::app
