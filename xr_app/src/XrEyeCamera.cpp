#include "XrEyeCamera.hpp"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/Check.hpp"

namespace thinvol::app {

EyeRender eyeRender(const EyePose& eyeLocal, const EyeFov& fov, const glm::dmat4& T_flat_local,
                    int width, int height) {
  CHECK(width > 0 && height > 0);
  const glm::dmat3 R(T_flat_local);  // rotation times the uniform scale
  const double scale = glm::length(R[0]);
  const glm::dquat rot = glm::normalize(glm::quat_cast(R / scale));
  EyeRender r;
  r.width = width;
  r.height = height;
  r.fov = fov;
  const glm::dvec3 eye = glm::dvec3(T_flat_local * glm::dvec4(eyeLocal.position, 1.0));
  r.camera = Camera::fromPose(eye, rot * eyeLocal.orientation,
                              {fov.left, fov.right, fov.up, fov.down}, width, height);
  // The target's distance only fixes a direction; keep it about the eye's
  // distance to the panel so float conversions stay well conditioned.
  r.camera.target = eye + r.camera.forward() * std::max(1.0, glm::length(eye));
  return r;
}

glm::dmat4 defaultPanelPose(const glm::dvec3& flatLo, const glm::dvec3& flatHi,
                            double panelWidthM) {
  const double widthMm = std::max(flatHi.x - flatLo.x, 1e-9);
  double scale = 0.001;  // metres per mm: life-size
  if (panelWidthM > 0.0)
    scale = panelWidthM / widthMm;
  else if (widthMm * 0.001 > 2.5)
    scale = 2.5 / widthMm;
  const glm::dvec3 centre = 0.5 * (flatLo + flatHi);
  glm::dmat4 T = glm::translate(glm::dmat4(1.0), glm::dvec3(0.0, 0.0, -1.2));
  T = glm::scale(T, glm::dvec3(scale));
  return glm::translate(T, -centre);
}

glm::dmat4 poseMatrix(const glm::dvec3& position, const glm::dquat& orientation) {
  glm::dmat4 T = glm::mat4_cast(orientation);
  T[3] = glm::dvec4(position, 1.0);
  return T;
}

}  // namespace thinvol::app
