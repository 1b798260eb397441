// The `dome` phantom (spec §6): a spherical cap, non-developable like the
// armadillo carapace, so M_flat cannot be isometric. M_flat is a square grid
// whose points map to the sphere by the azimuthal equidistant projection
// about the pole: geodesic distance from the pole ρ = Rθ and azimuth φ are
// kept, circles of latitude are stretched by θ / sin θ. The ink is defined in
// flat coordinates, so truth.png is exact in the flat view. Front side: the
// outside (convex side, facing +z at the pole).
#include <cmath>

#include "PhantomCommon.hpp"

namespace thinvol::phantom {

Phantom makeDome() {
  // A 0.5 mm grid (non-unit spacing) and a non-zero origin.
  const glm::ivec3 dims(150, 150, 56);
  const double spacing = 0.5;
  const glm::dvec3 origin(10.0, -20.0, 5.0);
  const double R = 40.0;     // sphere radius, mm
  const double half = 28.0;  // flat square [-28, 28]² mm: θ up to 0.99 rad at its corners
  const glm::dvec3 extent = glm::dvec3(dims - 1) * spacing;
  // The pole 3 mm below the top of the volume, centred in x and y.
  const glm::dvec3 centre = origin + glm::dvec3(0.5 * extent.x, 0.5 * extent.y, extent.z - 3.0 - R);

  SheetMaterial mat;
  mat.thickness = 2.5 * spacing;
  mat.inkThickness = 2.0 * spacing;
  mat.ramp = spacing;
  mat.bodyValue = 100.0;
  mat.inkValue = 240.0;

  // Three lines of text, 2 mm strokes (4 voxels), 14 mm capitals.
  const Rect2 domain{{-half, -half}, {half, half}};
  InkMask ink(domain, 0.25 * spacing, mat.ramp);
  ink.addText({"THIN", "DOME", "CAP"}, 2.0, 2.0, {0.0, 0.0});

  // Azimuthal equidistant map of flat (x, y): θ = |(x, y)| / R about the
  // pole, same azimuth. Near the pole it is (x, y, R) + O(ρ²), so the flat
  // CCW winding gives ∂S/∂x × ∂S/∂y = +z there: the normal points outwards.
  auto sphere = [&](double x, double y) {
    double rho = std::hypot(x, y), theta = rho / R;
    double radial = rho > 0.0 ? R * std::sin(theta) / rho : 1.0;  // R sin θ / ρ -> 1
    return centre + glm::dvec3(radial * x, radial * y, R * std::cos(theta));
  };
  MeshPair mesh =
      gridMesh(uniformSamples(-half, half, 0.7), uniformSamples(-half, half, 0.7), sphere);

  Volume volume(dims, VoxelType::U8);
  volume.setOrigin(origin);
  volume.setSpacing(glm::dvec3(spacing));
  const double thetaMax = std::sqrt(2.0) * half / R;
  fillVolume(
      volume,
      [&](const glm::dvec3& p) {
        glm::dvec3 q = p - centre;
        double d = glm::length(q), w = d - R;  // along the outward normal
        if (std::abs(w) > mat.reach()) return 0.0;
        double s = std::hypot(q.x, q.y), theta = std::atan2(s, q.z);
        if (theta > thetaMax + 0.05) return 0.0;
        // Inverse map: the ray from the centre keeps θ and φ.
        glm::dvec2 flat = s > 0.0 ? glm::dvec2(q.x, q.y) * (R * theta / s) : glm::dvec2(0.0);
        double edge = slab(flat.x, -half, half, mat.ramp) * slab(flat.y, -half, half, mat.ramp);
        if (edge <= 0.0) return 0.0;
        return inkedSheetValue(mat, ink, flat.x, flat.y, w, edge);
      },
      kNoise, 0xd03eull);

  PhantomMeta meta = inkSheetMeta(mat, kNoise);
  meta.fitWidth = 448;  // 0.125 mm per pixel, 4 pixels per voxel
  meta.description =
      "spherical cap of radius 40 mm (non-developable), 1.25 mm thick on a 0.5 mm grid, text on "
      "its outer (convex) face, the front side; M_flat = azimuthal equidistant map of a 56 mm "
      "square about the pole";
  return finishPhantom("dome", std::move(volume), std::move(mesh), ink, std::move(meta));
}

}  // namespace thinvol::phantom
