// From an XR eye (pose and asymmetric field of view, in the LOCAL space, in
// metres) and the panel's placement to a thinvol::Camera in M_flat's frame
// (mm) — pure math, no OpenXR types, so tests can reproduce every eye.
//
// The eye is rendered with the runtime's exact asymmetric frustum
// (Camera::fromPose with the XrFovf angles), W x H pixels, so the
// projection layer reports the runtime's own pose and fov unchanged.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "scene/Camera.hpp"

namespace thinvol::app {

struct EyePose {
  glm::dvec3 position{0.0};
  glm::dquat orientation{1, 0, 0, 0};  // OpenXR: the view looks along -z, +y up
};

// XrFovf's convention: angles in radians, left and down usually negative.
struct EyeFov {
  double left = -0.5, right = 0.5, up = 0.5, down = -0.5;
};

struct EyeRender {
  Camera camera;              // asymmetric perspective camera in M_flat's frame
  int width = 0, height = 0;  // the eye image (= the camera's)
  EyeFov fov;                 // the frustum rendered: the runtime's
};

// T_flat_local maps LOCAL-space metres to M_flat's frame (mm); a similarity
// (rotation, translation, uniform scale).
EyeRender eyeRender(const EyePose& eyeLocal, const EyeFov& fov, const glm::dmat4& T_flat_local,
                    int width, int height);

// Spec §5 default placement: M_flat's bounding-box centre at (0, 0, -1.2) m
// in LOCAL, its +z towards the user, 1 mm = 1 mm while the panel is at most
// 2.5 m wide, else scaled to 2.5 m; panelWidthM > 0 overrides the width.
// Returns T_local_flat.
glm::dmat4 defaultPanelPose(const glm::dvec3& flatLo, const glm::dvec3& flatHi,
                            double panelWidthM = 0.0);

// A pose as a rigid matrix (T_space_pose) and back.
glm::dmat4 poseMatrix(const glm::dvec3& position, const glm::dquat& orientation);

}  // namespace thinvol::app
