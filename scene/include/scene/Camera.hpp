// Cameras for the CPU reference (and, later, the GPU views): perspective or
// orthographic, free position, and the `--fit` framing of spec §3.
#pragma once

#include <glm/glm.hpp>

namespace thinvol {

struct Ray {
  glm::dvec3 origin;
  glm::dvec3 direction;  // unit
};

struct Camera {
  enum class Kind { Perspective, Orthographic };
  Kind kind = Kind::Perspective;
  int width = 512, height = 512;
  glm::dvec3 eye{0, 0, 1}, target{0, 0, 0}, up{0, 1, 0};
  double fovYDegrees = 40.0;               // perspective
  double orthoWidth = 1, orthoHeight = 1;  // orthographic: the framed extent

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

  // Spec §3 `--fit`: looking along -z at the box [lo, hi] (xy), pixel (i, j)
  // centre -> x = x0 + (i+1/2) w/W, y = y1 - (j+1/2) h/H.
  static Camera fit(const glm::dvec3& lo, const glm::dvec3& hi, int width, int height);
  // With only a width: H = round(W * h / w), at least 1.
  static int fitHeight(const glm::dvec3& lo, const glm::dvec3& hi, int width);
};

}  // namespace thinvol
