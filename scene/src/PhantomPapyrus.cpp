// The `papyrus` phantom (spec §6): a sheet folded twice (a Z-fold, two 180°
// folds), text on its front face. The front faces up on the bottom and top
// layers and down on the middle one, on the inside of the first fold and the
// outside of the second: only the unrolled view reads all of it.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "PhantomCommon.hpp"

namespace thinvol::phantom {

namespace {

// The sheet's centre curve in the x-z plane, by arc length u: layer 1 at
// z = zb from xa to xb (+x), fold 1 a semicircle about (xb, zb + R), layer 2
// at zb + 2R from xb back to xa (-x), fold 2 about (xa, zb + 3R), layer 3 at
// zb + 4R from xa to xb (+x). The sheet is S(u, v) = (x(u), v, z(u)); its
// normal ∂S/∂u × ∂S/∂v = (-z'(u), 0, x'(u)) is +z on layers 1 and 3, -z on
// layer 2, towards the centre of fold 1 and away from the centre of fold 2.
struct ZFold {
  double xa, xb, zb, radius;

  double straight() const { return xb - xa; }
  double bend() const { return std::numbers::pi * radius; }
  double length() const { return 3.0 * straight() + 2.0 * bend(); }
  // Arc length where each piece starts.
  double start(int piece) const {
    static constexpr int kStraight[5] = {0, 1, 1, 2, 2}, kBend[5] = {0, 0, 1, 1, 2};
    return kStraight[piece] * straight() + kBend[piece] * bend();
  }

  // Point on the centre curve at arc length u (u in [0, length]).
  glm::dvec2 point(double u) const {
    const double L = straight(), R = radius;
    if (u <= start(1)) return {xa + u, zb};
    if (u <= start(2)) {
      double a = (u - start(1)) / R;
      return {xb + R * std::sin(a), zb + R - R * std::cos(a)};
    }
    if (u <= start(3)) return {xb - (u - start(2)), zb + 2.0 * R};
    if (u <= start(4)) {
      double a = (u - start(3)) / R;
      return {xa - R * std::sin(a), zb + 3.0 * R - R * std::cos(a)};
    }
    return {xa + std::min(u - start(4), L), zb + 4.0 * R};
  }

  // Sheet coordinates of a point (x, z): (u, w) on the nearest piece, w along
  // the normal. Beyond the free ends (u < 0, u > length) u keeps running so
  // that the sheet's end ramp applies.
  glm::dvec2 local(double x, double z) const {
    const double R = radius;
    double best = 1e300;
    glm::dvec2 result(0.0);
    auto consider = [&](double dist, double u, double w) {
      if (dist < best) {
        best = dist;
        result = {u, w};
      }
    };
    // Straight layers: distance to the segment, u along it.
    auto layer = [&](int piece, double zLayer, double dir, bool firstFree, bool lastFree) {
      double t = dir > 0 ? x - xa : xb - x;  // position along the layer
      double tc = std::clamp(t, firstFree ? -1e300 : 0.0, lastFree ? 1e300 : straight());
      double dx = t - tc, dz = z - zLayer;
      consider(std::hypot(dx, dz), start(piece) + t, dir * dz);
    };
    layer(0, zb, +1.0, true, false);
    layer(2, zb + 2.0 * R, -1.0, false, false);
    layer(4, zb + 4.0 * R, +1.0, false, true);
    // Fold 1 covers x >= xb; the normal points to its centre: w = R - dist.
    double qx = x - xb, qz = z - (zb + R);
    if (qx >= 0.0) {
      double d = std::hypot(qx, qz);
      consider(std::abs(d - R), start(1) + R * std::atan2(qx, -qz), R - d);
    }
    // Fold 2 covers x <= xa; the normal points away from its centre.
    qx = x - xa;
    qz = z - (zb + 3.0 * R);
    if (qx <= 0.0) {
      double d = std::hypot(qx, qz);
      consider(std::abs(d - R), start(3) + R * std::atan2(-qx, -qz), d - R);
    }
    return result;
  }
};

}  // namespace

Phantom makePapyrus() {
  const glm::ivec3 dims(150, 92, 44);
  const glm::dvec3 origin(-20.0, -45.5, 100.0);
  const double spacing = 1.0;
  const double R = 7.0;  // bend radius: 7 voxels, layers 14 mm apart
  const double straight = 120.0;
  const double xa = origin.x + 0.5 * ((dims.x - 1) * spacing - straight);
  const double zb = origin.z + 0.5 * ((dims.z - 1) * spacing - 4.0 * R);
  const ZFold fold{xa, xa + straight, zb, R};
  const double length = fold.length();  // ≈ 404 mm
  const double v0 = -42.0, v1 = 42.0;   // along y

  SheetMaterial mat;
  mat.thickness = 2.5;
  mat.inkThickness = 2.0;
  mat.ramp = spacing;
  mat.bodyValue = 100.0;
  mat.inkValue = 240.0;

  const Rect2 domain{{0.0, v0}, {length, v1}};
  InkMask ink(domain, 0.25, mat.ramp);
  ink.addText({"FOLDED TWICE", "READ ALL LAYERS"}, 4.0, 2.0, {0.5 * length, 0.5 * (v0 + v1)});

  // u samples: every ≤ 1.5 mm on the layers, ≤ 1 mm on the folds (chord
  // error < 0.02 mm at R = 7), with vertices on every junction.
  std::vector<double> us;
  for (int piece = 0; piece < 5; ++piece) {
    double a = fold.start(piece), b = piece < 4 ? fold.start(piece + 1) : length;
    std::vector<double> s = uniformSamples(a, b, piece % 2 == 0 ? 1.5 : 1.0);
    us.insert(us.end(), s.begin() + (piece == 0 ? 0 : 1), s.end());
  }
  MeshPair mesh = gridMesh(us, uniformSamples(v0, v1, 3.0), [&](double u, double v) {
    glm::dvec2 c = fold.point(u);
    return glm::dvec3(c.x, v, c.y);
  });

  Volume volume(dims, VoxelType::U8);
  volume.setOrigin(origin);
  volume.setSpacing(glm::dvec3(spacing));
  fillVolume(
      volume,
      [&](const glm::dvec3& p) {
        if (p.y < v0 - mat.ramp || p.y > v1 + mat.ramp) return 0.0;
        glm::dvec2 uw = fold.local(p.x, p.z);
        if (std::abs(uw.y) > mat.reach()) return 0.0;
        double edge = slab(uw.x, 0.0, length, mat.ramp) * slab(p.y, v0, v1, mat.ramp);
        return inkedSheetValue(mat, ink, uw.x, p.y, uw.y, edge);
      },
      kNoise, 0x9a9e705ull);

  PhantomMeta meta = inkSheetMeta(mat, kNoise);
  meta.fitWidth = 480;
  meta.description =
      "Z-folded sheet: three 120 mm layers 14 mm apart joined by two 180-degree folds of radius "
      "7 mm, 2.5 mm thick, text on the front face (up on layers 1 and 3, down on layer 2); flat "
      "u = arc length along the folded centre curve, v = y";
  return finishPhantom("papyrus", std::move(volume), std::move(mesh), ink, std::move(meta));
}

}  // namespace thinvol::phantom
