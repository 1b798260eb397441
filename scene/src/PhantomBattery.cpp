// The `battery` phantom (spec §6): a jelly roll of two interleaved spiral
// electrodes, A at r = bθ and B half a winding further out at r = b(θ + π).
// M_curv follows electrode A; its defects are bright inclusions (elliptic in
// flat coordinates) inside the electrode, and truth.png is their mask.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "PhantomCommon.hpp"
#include "PhantomSpiral.hpp"

namespace thinvol::phantom {

Phantom makeBattery() {
  constexpr double kPi = std::numbers::pi;
  const glm::ivec3 dims(128, 128, 64);
  const double gap = 12.0;  // between windings of A; B sits 6 mm from A on either side
  const double b = gap / (2.0 * kPi);
  const double theta0 = 12.0 / b, theta1 = theta0 + 3.25 * 2.0 * kPi;
  const ArchimedeanSpiral electrodeA(0.0, b, theta0, theta1);
  const ArchimedeanSpiral electrodeB(b * kPi, b, theta0, theta1);
  const double length = electrodeA.length(), lengthB = electrodeB.length();
  const double v0 = 4.0, v1 = 60.0;
  // Origin zero, unit spacing: index = physical position; the roll's axis
  // is the volume's centre.
  const glm::dvec2 axis(0.5 * (dims.x - 1), 0.5 * (dims.y - 1));

  SheetMaterial mat;
  mat.thickness = 2.0;
  mat.inkThickness = 0.0;
  mat.ramp = 1.0;
  mat.bodyValue = 110.0;
  const double defectValue = 240.0;

  // Twelve elliptic inclusions spread along A, placed by a hash (the same on
  // every platform), 12-24 mm by 8-18 mm.
  const Rect2 domain{{0.0, v0}, {length, v1}};
  InkMask defects(domain, 0.25, mat.ramp);
  constexpr int kDefects = 12;
  for (int i = 0; i < kDefects; ++i) {
    auto h = [&](int k) { return hash01(0xba77e7ull * 131 + std::uint64_t(i) * 16 + k); };
    glm::dvec2 axes(6.0 + 6.0 * h(0), 4.0 + 5.0 * h(1));
    double margin = std::max(axes.x, axes.y) + 3.0;
    double u = (i + 0.5 + 0.5 * (h(2) - 0.5)) * length / kDefects;
    u = std::clamp(u, margin, length - margin);
    double v = v0 + margin + (v1 - v0 - 2.0 * margin) * h(3);
    defects.addEllipse({u, v}, axes, kPi * h(4));
  }

  MeshPair mesh = gridMesh(uniformSamples(0.0, length, 1.5), uniformSamples(v0, v1, 3.0),
                           [&](double u, double v) {
                             glm::dvec2 c = electrodeA.point(electrodeA.thetaAtArcLength(u));
                             return glm::dvec3(axis + c, v);
                           });

  Volume volume(dims, VoxelType::U8);
  const double rMin = electrodeA.radius(theta0) - mat.reach() - 2.0;
  const double rMax = electrodeB.radius(theta1) + mat.reach() + 2.0;
  fillVolume(
      volume,
      [&](const glm::dvec3& p) {
        glm::dvec2 q = glm::dvec2(p) - axis;
        double rho = glm::length(q);
        if (rho < rMin || rho > rMax || p.z < v0 - mat.ramp || p.z > v1 + mat.ramp) return 0.0;
        double along = slab(p.z, v0, v1, mat.ramp);
        double value = 0.0;
        ArchimedeanSpiral::Closest a = electrodeA.closest(q);
        if (std::abs(a.w) <= mat.reach()) {
          double body = slab(a.u, 0.0, length, mat.ramp) * along * mat.body(a.w);
          double m = body > 0.0 ? defects.coverage({a.u, p.z}) : 0.0;
          value = body * (mat.bodyValue + (defectValue - mat.bodyValue) * m);
        }
        ArchimedeanSpiral::Closest c = electrodeB.closest(q);
        if (std::abs(c.w) <= mat.reach())
          value += slab(c.u, 0.0, lengthB, mat.ramp) * along * mat.body(c.w) * mat.bodyValue;
        return value;
      },
      kNoise, 0xba77ull);

  PhantomMeta meta;
  meta.sheetThickness = mat.thickness;
  meta.inkThickness = 0.0;
  // The defects fill the electrode's thickness: sample it and one voxel more
  // on each side; electrode B is 6 mm away.
  meta.front = 0.5 * mat.thickness + mat.ramp;
  meta.back = 0.5 * mat.thickness + mat.ramp;
  // At a defect's edge (coverage 1/2) the value is (110 + 240) / 2 = 175:
  // the window and the iso value are centred there, so thresholding the mip
  // falls on the exact boundary; the electrodes (110) stay black.
  meta.iso = 0.5 * (mat.bodyValue + defectValue);
  meta.tfMin = meta.iso - 45.0;
  meta.tfMax = meta.iso + 45.0;
  meta.mode = RenderMode::Mip;
  meta.fitWidth = 640;
  meta.description =
      "jelly roll: electrode A at r = b*theta (3.25 windings 12 mm apart, 2 mm thick, value 110) "
      "interleaved with electrode B at r = b*(theta + pi); 12 bright elliptic inclusions (240) "
      "inside electrode A are the defects; M_curv follows A, flat u = arc length, v = z";
  return finishPhantom("battery", std::move(volume), std::move(mesh), defects, std::move(meta));
}

}  // namespace thinvol::phantom
