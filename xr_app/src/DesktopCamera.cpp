#include "DesktopCamera.hpp"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace thinvol::app {

void DesktopCamera::reset() {
  int w = camera_.width, h = camera_.height;
  bool inside = inside_;
  camera_ = start_;
  inside_ = startInside_;
  resize(w, h);
  setInside(inside);
}

void DesktopCamera::resize(int width, int height) {
  camera_.width = std::max(1, width);
  camera_.height = std::max(1, height);
  camera_.orthoWidth = camera_.orthoHeight * double(camera_.width) / double(camera_.height);
}

void DesktopCamera::orbit(double dx, double dy) {
  glm::dvec3 up = glm::normalize(camera_.up);
  glm::dvec3 offset = camera_.eye - camera_.target;
  // Yaw about the up axis, pitch about the view's right axis (0.3° per pixel),
  // the pitch kept away from the poles so that up stays valid.
  glm::dmat4 yaw = glm::rotate(glm::dmat4(1.0), glm::radians(-0.3 * dx), up);
  offset = glm::dvec3(yaw * glm::dvec4(offset, 0.0));
  glm::dvec3 right = glm::normalize(glm::cross(-offset, up));
  double angle = std::acos(std::clamp(glm::dot(glm::normalize(offset), up), -1.0, 1.0));
  double pitch = std::clamp(glm::radians(-0.3 * dy), 0.02 - angle, M_PI - 0.02 - angle);
  glm::dmat4 rot = glm::rotate(glm::dmat4(1.0), -pitch, right);
  offset = glm::dvec3(rot * glm::dvec4(offset, 0.0));
  camera_.eye = camera_.target + offset;
}

void DesktopCamera::pan(double dx, double dy) {
  glm::dvec3 fwd = camera_.target - camera_.eye;
  double dist = glm::length(fwd);
  glm::dvec3 right = glm::normalize(glm::cross(fwd, camera_.up));
  glm::dvec3 up = glm::normalize(glm::cross(right, fwd));
  // World units per pixel at the target's depth: the view then follows the cursor.
  double extent = camera_.kind == Camera::Kind::Orthographic
                      ? camera_.orthoHeight
                      : 2.0 * dist * std::tan(0.5 * glm::radians(camera_.fovYDegrees));
  double perPixel = extent / camera_.height;
  glm::dvec3 move = (-dx * right + dy * up) * perPixel;
  camera_.eye += move;
  camera_.target += move;
}

void DesktopCamera::zoom(double steps) {
  double f = std::pow(0.9, steps);
  if (camera_.kind == Camera::Kind::Orthographic) {
    camera_.orthoHeight *= f;
    camera_.orthoWidth *= f;
  } else {
    camera_.eye = camera_.target + (camera_.eye - camera_.target) * f;
  }
}

void DesktopCamera::setPerspective(bool perspective) {
  auto kind = perspective ? Camera::Kind::Perspective : Camera::Kind::Orthographic;
  if (kind == camera_.kind) return;
  double dist = glm::length(camera_.eye - camera_.target);
  double tanHalf = std::tan(0.5 * glm::radians(camera_.fovYDegrees));
  if (perspective) {
    // The same extent at the target: move the eye to where the frustum frames it.
    double want = 0.5 * camera_.orthoHeight / tanHalf;
    camera_.eye = camera_.target + (camera_.eye - camera_.target) * (want / dist);
  } else {
    camera_.orthoHeight = 2.0 * dist * tanHalf;
  }
  camera_.kind = kind;
  resize(camera_.width, camera_.height);
}

void DesktopCamera::setInside(bool inside) {
  if (inside == inside_) return;
  inside_ = inside;
  camera_.eye.z = 2.0 * camera_.target.z - camera_.eye.z;
}

}  // namespace thinvol::app
