// The `scroll` phantom (spec §6): an Archimedean spiral sheet with two lines
// of text on its outer face, the classical view's letters overlapping across
// windings, the thin view unrolling them into one readable panel.
#include <cmath>
#include <numbers>

#include "PhantomCommon.hpp"
#include "PhantomSpiral.hpp"

namespace thinvol::phantom {

Phantom makeScroll() {
  constexpr double kPi = std::numbers::pi;
  // Geometry in mm on a 1 mm grid whose origin is not zero (the spiral's axis
  // is x = y = 0, the volume's centre).
  const glm::ivec3 dims(128, 128, 88);
  const glm::dvec3 origin(-63.5, -63.5, 20.0);
  const double gap = 12.0;             // between windings, 12 voxels
  const double b = gap / (2.0 * kPi);  // r = bθ
  const double r0 = 16.0;
  const double theta0 = r0 / b, theta1 = theta0 + 3.0 * 2.0 * kPi;  // three windings
  const ArchimedeanSpiral spiral(0.0, b, theta0, theta1);
  const double length = spiral.length();  // ≈ 641 mm
  const double v0 = 26.0, v1 = 101.0;     // sheet height along z

  SheetMaterial mat;
  mat.thickness = 2.5;
  mat.inkThickness = 2.0;
  mat.ramp = 1.0;
  mat.bodyValue = 100.0;
  mat.inkValue = 240.0;

  // Text along the whole length: 4 mm strokes (4 voxels), capitals 28 mm tall.
  const Rect2 domain{{0.0, v0}, {length, v1}};
  InkMask ink(domain, 0.25, mat.ramp);
  // The block is centred at z = 64 so that stroke edges fall on whole mm,
  // half a pixel from the fit view's pixel centres (at half mm in z), not on them.
  ink.addText({"THE SCROLL IS UNROLLED", "AND EVERY LINE IS READ"}, 4.0, 2.0, {0.5 * length, 64.0});

  // Flat u is the exact arc length; vertices every ≤ 1.5 mm along it (chord
  // error < 0.02 mm at r = 16 mm) and every ≤ 3 mm along the ruling z.
  MeshPair mesh = gridMesh(uniformSamples(0.0, length, 1.5), uniformSamples(v0, v1, 3.0),
                           [&](double u, double v) {
                             glm::dvec2 c = spiral.point(spiral.thetaAtArcLength(u));
                             return glm::dvec3(c, v);
                           });

  Volume volume(dims, VoxelType::U8);
  volume.setOrigin(origin);
  const double rMin = spiral.radius(theta0) - mat.reach() - 2.0;
  const double rMax = spiral.radius(theta1) + mat.reach() + 2.0;
  fillVolume(
      volume,
      [&](const glm::dvec3& p) {
        double rho = std::hypot(p.x, p.y);
        if (rho < rMin || rho > rMax || p.z < v0 - mat.ramp || p.z > v1 + mat.ramp) return 0.0;
        ArchimedeanSpiral::Closest c = spiral.closest({p.x, p.y});
        if (std::abs(c.w) > mat.reach()) return 0.0;
        double edge = slab(c.u, 0.0, length, mat.ramp) * slab(p.z, v0, v1, mat.ramp);
        return inkedSheetValue(mat, ink, c.u, p.z, c.w, edge);
      },
      kNoise, 0x5c8011ull);

  PhantomMeta meta = inkSheetMeta(mat, kNoise);
  meta.fitWidth = 640;  // about 1 pixel per mm of arc length
  meta.description =
      "Archimedean spiral sheet r = b*theta, 3 windings 12 mm apart, 2.5 mm thick, two lines of "
      "text on its outer face (the front side = M_curv's normal = outwards); flat u = exact arc "
      "length, v = z";
  return finishPhantom("scroll", std::move(volume), std::move(mesh), ink, std::move(meta));
}

}  // namespace thinvol::phantom
