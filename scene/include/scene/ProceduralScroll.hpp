// ProceduralScroll: a rolled scroll as a VolumeSource whose voxels are
// computed on request, for streaming benchmarks and tests at sizes no disk
// holds (10000³ uint16 = 2 TB): nothing is stored, opening is O(1).
//
// The scroll: an Archimedean spiral sheet r(θ) = r0 + bθ, θ in [0, 2π n]
// (n windings, b = gap / 2π) about the vertical axis through the centre of
// the full volume, over z in [zLo, zHi]. Every voxel is classified by the
// nearest winding at its polar angle φ (θ = φ + 2πk, k the radially nearest),
// w = (ρ - r(θ)) · cos α its signed distance across the sheet (the radial gap
// projected onto the sheet's normal, α the pitch angle: the normal distance
// to first order, exact on the sheet itself), u its arc length from θ = 0:
//
//   value = edge_z · edge_u · (body · [|w| <= h/2] + ink · [h/2 < w <= h/2 + t] · text(u, z)
//                              + [-h/2 <= w <= h/2 + t] · noise)
//
// each bracket a box filter one voxel of the level wide (exact 1-D box
// coverage across the sheet, and of the text bitmap over the voxel's
// u×z square through a summed-area table), so edges are anti-aliased and a
// coarse level keeps the sheet's mass. Air (outside the sheet and its ink) is
// exactly 0 and has no noise, so chunks between windings and outside the roll
// are uniform: a conservative polar bound per chunk (its ρ and φ ranges
// against every winding's radius interval) answers them as absent without
// touching a voxel. The noise (only where the sheet is) is a 32-bit hash of
// the voxel index: mean noise / 2 at every level, spread noise / 2^(1.5 l) at
// level l (that of a mean of 8^l samples).
//
// Levels: level l is 2^l coarser (dims halved rounding up, as ZarrWriter
// makes pyramids; the first coarse voxel centred on its 2^l fine voxels,
// spacing 2^l s), added until every axis is <= 128; each is the same function
// evaluated at its voxel centres with the level's filter width, not the mean
// of the finer level (close to it; tests bound the difference).
// Chunks are 128³ at every level, clamped to the level's dims.
//
// A crop: the source may be a window [cropLo, cropLo + dims) of the full
// scroll's level-0 grid (the on-disk bench store); placement stays physical
// (origin = cropLo · s), so meshes of the full scroll fit the crop.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Mesh.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol {

struct ProceduralScrollParams {
  glm::ivec3 fullDims{10000};  // the whole scroll's level-0 grid
  double spacing = 0.008;      // mm (isotropic)
  glm::ivec3 cropLo{0};        // this source's window in the full grid
  glm::ivec3 dims{0};          // 0: fullDims - cropLo
  int chunk = 128;
  int threads = 0;  // readChunks workers; 0: hardware concurrency

  // Geometry, mm; the axis through the centre of the full volume.
  double innerRadius = 6.0;      // r0 = r(θ = 0)
  double windingGap = 5.0;       // radial distance between windings
  double windings = 6.0;         // θ1 = 2π windings
  double zLo = 4.0, zHi = 76.0;  // the sheet's height
  double thickness = 0.16;       // h: the papyrus body
  double inkThickness = 0.04;    // t: the ink layer on the outer face
  double fontUnit = 0.1;         // mm per text bitmap cell (capitals 7 cells tall)
  // uint16 values.
  double bodyValue = 20000.0, inkValue = 42000.0, noise = 1500.0;
  std::uint32_t seed = 0x5c8011u;

  // The 10000³ scroll (10¹² voxels, 2 TB as uint16) at 8 µm.
  static ProceduralScrollParams huge();
  // The same 80 mm scroll on a side³ grid (spacing 80 / side mm), its sheet,
  // ink and letters at least 2-3 voxels thick so that small instances
  // (tests) keep their structure.
  static ProceduralScrollParams scaledTo(int side);
};

// One winding's strip of the sheet, for a shell (M_curv on the sheet's
// middle surface w = 0, M_flat = (u - u_start, z - z_start, 0)).
struct ScrollSegment {
  int winding = 3;                      // 0: the innermost
  double centreAngle = 0.0;             // polar angle of the strip's middle (rad, from +x)
  double arcLength = 16.0;              // mm along the sheet
  double zCentre = 40.0, height = 8.0;  // mm
  int verticesU = 2000, verticesV = 500;
};

class ProceduralScroll final : public VolumeSource {
 public:
  explicit ProceduralScroll(const ProceduralScrollParams& params);
  ~ProceduralScroll() override;

  std::vector<Result<ChunkData>> readChunks(int level, std::span<const glm::ivec3> chunks) override;
  // Absent where the chunk bound says air, else Unknown (computed on read).
  ChunkPresence presence(int level, glm::ivec3 chunk) override;

  const ProceduralScrollParams& params() const { return params_; }
  // The voxel function at one voxel of a level, evaluated directly (the
  // oracle of readChunks; slow).
  std::uint16_t voxel(int level, glm::ivec3 index) const;
  // Whether a chunk may hold a non-zero voxel (false: provably all air).
  bool chunkMayHoldSheet(int level, glm::ivec3 chunk) const;

  // The strip as a mesh pair (faces CCW in M_flat; M_curv's normal points
  // outwards, to the ink side), physical mm like the levels.
  MeshPair segmentMesh(const ScrollSegment& segment) const;
  // Physical bounding box of the strip's M_curv.
  void segmentBounds(const ScrollSegment& segment, glm::dvec3& lo, glm::dvec3& hi) const;
  // The voxel window of the full grid of `dims` voxels centred on the
  // strip's box (clamped into the full grid): the crop for a store.
  glm::ivec3 cropAround(const ScrollSegment& segment, glm::ivec3 dims) const;

  struct Impl;

 private:
  ProceduralScrollParams params_;
  std::unique_ptr<Impl> impl_;
};

std::unique_ptr<ProceduralScroll> makeProceduralScroll(const ProceduralScrollParams& params);

}  // namespace thinvol
