// Pointer sources (issue 4 item 1): each one reduces to a PointerRay in
// M_flat's frame, so brushes and tools never know which device is in use.
#include "interaction/Pointer.hpp"

#include <cmath>

namespace thinvol::interaction {

PointerRay pointerFromCursor(const Camera& camera, double x, double y) {
  Ray r = camera.rayThrough(x, y);
  return {r.origin, r.direction};
}

BrushShape brushForScreenCircle(const Camera& camera, double radiusPixels) {
  BrushShape shape;
  const double r = radiusPixels > 0.0 ? radiusPixels : 0.0;
  if (camera.kind == Camera::Kind::Orthographic) {
    // Orthographic rays are parallel: the brush has the same world radius at
    // every depth, a cylinder (spec §4).
    shape.kind = BrushShape::Kind::Cylinder;
    shape.radius = r * camera.orthoHeight / camera.height;
  } else {
    // pixelRay's ray r pixels from the centre leans by atan(2 r tan(fovY/2) / H).
    shape.kind = BrushShape::Kind::Cone;
    double tanY = std::tan(0.5 * glm::radians(camera.fovYDegrees));
    shape.angleDegrees = glm::degrees(std::atan(2.0 * r * tanY / camera.height));
  }
  return shape;
}

PointerRay pointerFromPose(const glm::dmat4& T_panel_world, const glm::dvec3& originWorld,
                           const glm::dvec3& directionWorld) {
  glm::dvec4 o = T_panel_world * glm::dvec4(originWorld, 1.0);
  glm::dvec3 d = glm::dmat3(T_panel_world) * directionWorld;
  return {glm::dvec3(o) / o.w, d};
}

std::optional<glm::dvec3> hitPlaneZ0(const PointerRay& ray) {
  const double dz = ray.direction.z;
  if (!(std::abs(dz) > 1e-12 * glm::length(ray.direction))) return std::nullopt;
  const double t = -ray.origin.z / dz;
  if (!(t > 0.0) || !std::isfinite(t)) return std::nullopt;
  glm::dvec3 p = ray.origin + t * ray.direction;
  p.z = 0.0;
  return p;
}

}  // namespace thinvol::interaction
