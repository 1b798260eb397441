// Pointer rays from every input source (issue 4 item 1), all in M_flat's
// frame, which is the panel's local frame (spec §2), so that the tools see
// one abstraction whether a mouse, an XR controller or a script drives them.
#pragma once

#include <optional>

#include <glm/glm.hpp>

#include "interaction/Brush.hpp"
#include "scene/Camera.hpp"

namespace thinvol::interaction {

// Mouse + the flat view's camera (which looks at M_flat in its own frame):
// the ray through the cursor at continuous pixel coordinates (x, y), with
// Camera::rayThrough's convention (pixel (i, j)'s centre at (i+0.5, j+0.5)).
PointerRay pointerFromCursor(const Camera& camera, double x, double y);

// The brush matching the paper's screen-space circle of radiusPixels around
// the cursor (Sect. 5.2): for a perspective camera, a cone whose half-angle
// is the angle the circle subtends at the view centre,
// atan(radiusPixels · 2 tan(fovY/2) / height); for an orthographic camera, a
// cylinder of radius radiusPixels · orthoHeight / height (world units).
// A radius <= 0 gives a brush that selects nothing.
BrushShape brushForScreenCircle(const Camera& camera, double radiusPixels);

// XR: a controller's aim pose (origin and direction in world / stage space)
// mapped into the panel's frame by T_panel_world (rigid, possibly with a
// uniform scale when the user scales the panel; a cone's angle is invariant
// under both, so the same brush selects the same vertices).
PointerRay pointerFromPose(const glm::dmat4& T_panel_world, const glm::dvec3& originWorld,
                           const glm::dvec3& directionWorld);

// Where the ray meets its frame's plane z = 0 (the panel's plane when the
// ray is in M_flat's frame, a quad layer's in the quad's frame), with z set
// to exactly 0; none when the ray runs parallel to the plane (|d.z| <=
// 1e-12 |d|), is not finite, or points away from it (the hit is not
// ahead of the origin).
std::optional<glm::dvec3> hitPlaneZ0(const PointerRay& ray);

}  // namespace thinvol::interaction
