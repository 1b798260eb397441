// The brush of spec §4 / paper Sect. 5.2: a pointer ray in M_flat's frame and
// a cone (apex at the pointer origin, half-angle in degrees) or a cylinder
// (radius in world units, for orthographic views). A vertex at axial depth a
// and distance ρ from the axis is inside when ρ <= r_a and a >= 0; its weight
// is exp(-2 (ρ / r_a)^2) (a Gaussian with σ = r_a / 2).
//
// Exactly (d = direction / |direction|, p a vertex position, o the origin):
//   a = dot(p - o, d),  ρ = |p - o - a d|.
//   Cone:     r_a = a tan(angle); inside iff a > 0 and ρ <= r_a. A vertex at
//             the apex (a = 0) is outside: the cone has no width there, and
//             the weight ρ / r_a would be 0 / 0.
//   Cylinder: r_a = radius; inside iff a >= 0 and ρ <= radius (an orthographic
//             pointer starts on the camera plane and sees everything in front).
// Nothing is inside (weight 0, never NaN) for a zero, negative or non-finite
// angle or radius, a cone angle of 90° or more (no longer a cone), or a zero
// or non-finite direction. A pointer parallel to the panel needs no special
// case: the law is evaluated in 3-D.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

namespace thinvol::interaction {

struct PointerRay {
  glm::dvec3 origin{0.0};
  glm::dvec3 direction{0, 0, -1};  // need not be unit; normalised on use
};

struct BrushShape {
  enum class Kind { Cone, Cylinder };
  Kind kind = Kind::Cone;
  double angleDegrees = 2.5;  // cone half-angle (spec §4 default)
  double radius = 1.0;        // cylinder radius, world units
};

struct VertexWeight {
  std::uint32_t vertex = 0;
  double weight = 0.0;  // in (0, 1]
};

// The brush law for one point: the weight of position p (0 if outside).
double brushWeight(const PointerRay& ray, const BrushShape& shape, const glm::dvec3& p);

// Accelerated queries over the vertices of M_flat (a k-d tree, nanoflann).
// M_flat does not change during a session, so the index is built once.
class BrushIndex {
 public:
  explicit BrushIndex(const std::vector<glm::dvec3>& flatVertices);
  ~BrushIndex();
  BrushIndex(const BrushIndex&) = delete;
  BrushIndex& operator=(const BrushIndex&) = delete;

  // Every vertex inside the brush with its weight, sorted by vertex index;
  // identical to evaluating brushWeight on every vertex.
  std::vector<VertexWeight> evaluate(const PointerRay& ray, const BrushShape& shape) const;

  // The same by testing every vertex (the reference the index must match,
  // and the path evaluate() takes when the brush covers most of the panel).
  std::vector<VertexWeight> evaluateBruteForce(const PointerRay& ray,
                                               const BrushShape& shape) const;

  std::size_t vertexCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Benchmark for `thinvol bench` (issue 4): a flat grid of about `vertices`
// vertices over 1000 mm x 1000 mm (z = 0), a BrushIndex over it, and the
// median wall time in milliseconds of one evaluate() with the default cone
// (2.5°) from 500 mm above the panel, slightly oblique, over `repeats` runs.
double measureBrushMilliseconds(std::size_t vertices, int repeats);

}  // namespace thinvol::interaction
