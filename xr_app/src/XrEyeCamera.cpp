#include "XrEyeCamera.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/Check.hpp"

namespace thinvol::app {

EyeRender eyeRender(const EyePose& eyeLocal, const EyeFov& fov, const glm::dmat4& T_flat_local,
                    int width, int height) {
  CHECK(width > 0 && height > 0);
  const double tl = std::tan(fov.left), tr = std::tan(fov.right);
  const double tu = std::tan(fov.up), td = std::tan(fov.down);
  CHECK(tr > tl && tu > td);
  // Square pixels covering the runtime's frustum, edges on multiples of p.
  const double p = std::max((tr - tl) / width, (tu - td) / height);
  const long kl = std::lround(0.5 * (tl + tr) / p - 0.5 * width);
  const long kr = kl + width;
  const long kt = std::lround(0.5 * (tu + td) / p + 0.5 * height);
  const long kb = kt - height;
  const long bigW = 2 * std::max(std::labs(kl), std::labs(kr));
  const long bigH = 2 * std::max(std::labs(kt), std::labs(kb));

  EyeRender r;
  r.width = width;
  r.height = height;
  r.cropX = int(kl + bigW / 2);
  r.cropY = int(bigH / 2 - kt);
  r.fov = {std::atan(kl * p), std::atan(kr * p), std::atan(kt * p), std::atan(kb * p)};

  const glm::dvec3 forwardLocal = eyeLocal.orientation * glm::dvec3(0, 0, -1);
  const glm::dvec3 upLocal = eyeLocal.orientation * glm::dvec3(0, 1, 0);
  const glm::dmat3 R(T_flat_local);  // rotation times the uniform scale
  Camera& c = r.camera;
  c.kind = Camera::Kind::Perspective;
  c.width = int(bigW);
  c.height = int(bigH);
  c.eye = glm::dvec3(T_flat_local * glm::dvec4(eyeLocal.position, 1.0));
  const glm::dvec3 forward = glm::normalize(R * forwardLocal);
  // The target's distance only fixes a direction; keep it about the eye's
  // distance to the panel so float conversions stay well conditioned.
  c.target = c.eye + forward * std::max(1.0, glm::length(c.eye));
  c.up = glm::normalize(R * upLocal);
  c.fovYDegrees = glm::degrees(2.0 * std::atan(0.5 * double(bigH) * p));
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
