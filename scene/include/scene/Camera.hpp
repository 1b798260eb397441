// Cameras for the CPU reference and the GPU views: perspective (symmetric,
// or an asymmetric frustum as OpenXR's per-eye XrFovf) or orthographic,
// free position, and the `--fit` framing of spec §3.
#pragma once

#include <vector>

#include <optional>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace thinvol {

struct Ray {
  glm::dvec3 origin;
  glm::dvec3 direction;  // unit
};

// An asymmetric perspective frustum, OpenXR's XrFovf: the angles (radians)
// of the left, right, up and down clipping planes from the view direction;
// left and down are negative for a frustum around the view direction.
struct FovAngles {
  double angleLeft = -0.5, angleRight = 0.5, angleUp = 0.5, angleDown = -0.5;
  bool operator==(const FovAngles&) const = default;
};

// The image plane at unit distance: x in [left, right], y in [down, up]
// (tangents of the frustum angles; symmetric: ±tanX, ±tanY).
struct FrustumTangents {
  double left, right, down, up;
};

struct Camera {
  enum class Kind { Perspective, Orthographic };
  Kind kind = Kind::Perspective;
  int width = 512, height = 512;
  glm::dvec3 eye{0, 0, 1}, target{0, 0, 0}, up{0, 1, 0};
  double fovYDegrees = 40.0;               // perspective, symmetric (when fov is empty)
  std::optional<FovAngles> fov;            // perspective: an asymmetric frustum instead
  double orthoWidth = 1, orthoHeight = 1;  // orthographic: the framed extent

  bool operator==(const Camera&) const = default;

  // The ray through the centre of pixel (i, j), row 0 at the top.
  Ray pixelRay(int i, int j) const;
  // The ray through continuous pixel coordinates (x right, y down; pixel
  // (i, j)'s centre is (i + 0.5, j + 0.5), where this is pixelRay(i, j) bit
  // for bit): a mouse cursor's pointer ray.
  Ray rayThrough(double x, double y) const;

  // The inverse of pixelRay: continuous pixel coordinates (x right, y down)
  // of a point, with pixel (i, j)'s centre at (i + 0.5, j + 0.5); every point
  // of pixelRay(i, j) projects there. A point not in front of a perspective
  // camera (at or behind the eye plane) has no image: both coordinates NaN,
  // so it falls inside no rectangle.
  glm::dvec2 project(const glm::dvec3& p) const;

  // The view basis (unit, right-handed: right × trueUp = -forward).
  glm::dvec3 forward() const;
  glm::dvec3 right() const;
  glm::dvec3 trueUp() const;
  // Perspective only: the frustum on the image plane at unit distance.
  FrustumTangents frustum() const;

  // The same camera moved by `offset` along its right vector, target too
  // (parallel view axes): a stereo eye, offset = ∓ipd/2 for left/right.
  Camera shifted(double offset) const;

  // The same camera seen in another frame: T_to_from is a similarity
  // (rotation, translation, uniform scale s > 0; no reflection) from this
  // camera's frame to the other. Eye and target are mapped, up rotated,
  // the orthographic extents scaled by s; angles and size are kept, so
  // every pixel ray maps onto the new camera's pixel ray (the world-in-
  // miniature renders the volume at the panel's eyes this way).
  Camera transformed(const glm::dmat4& T_to_from) const;

  // An OpenXR view: a pose (position, orientation; the view looks along -z
  // of the orientation, +y up) and its per-eye XrFovf, in the units of the
  // scene (the caller converts the stage's metres into the volume's frame).
  static Camera fromPose(const glm::dvec3& position, const glm::dquat& orientation,
                         const FovAngles& fov, int width, int height);

  // Spec §3 `--fit`: looking along -z at the box [lo, hi] (xy), pixel (i, j)
  // centre -> x = x0 + (i+1/2) w/W, y = y1 - (j+1/2) h/H.
  static Camera fit(const glm::dvec3& lo, const glm::dvec3& hi, int width, int height);
  // With only a width: H = round(W * h / w), at least 1.
  static int fitHeight(const glm::dvec3& lo, const glm::dvec3& hi, int width);
  // `--fit --up U`: looking along -z at the points (M_flat) with the image's
  // up along u (in the xy-plane, unit) and its right along (u.y, -u.x), the
  // points' extent along those two axes framed; height 0: from its aspect.
  // u = (0, 1) is fit(); u = (0, -1) the same picture turned by 180 degrees.
  static Camera fitUp(const std::vector<glm::dvec3>& points, const glm::dvec2& up, int width,
                      int height);
};

}  // namespace thinvol
