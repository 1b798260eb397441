// Residency: which bricks of a volume level a view can ever sample, for any
// camera, so that out-of-core streaming reads and keeps only those (spec §3:
// "only the bricks that the shell (or the classical view's crop box)
// touches need to be resident").
//
// The thin view (paper Eq. (8), spec §2) samples p + t r with p on M_curv,
// |r| = 1 (r = C_p r̄ normalised) and t in [offset - front, offset + back]
// (times the constant-thickness scale, capped), clipped to the box of voxel
// centres. Over all view directions r̄ a fragment's samples fill the ball of
// radius max(front, back) (+ |offset|) around p, so the sampled region is
// the union over the points x(b) of M_curv of balls B(x(b), R(b)): a swept
// triangle per face. A sample at continuous index s reads the eight voxels
// around it (trilinear, clamped to the edge), the central-difference gradient
// of the iso modes reads those around s ± 0.5 along each index axis. A brick
// is resident when one of the voxels it holds can be read this way.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "scene/RenderParams.hpp"
#include "scene/Shell.hpp"
#include "scene/Volume.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol {

// What changes the sampled region (and how the set is computed).
struct ResidencyParams {
  // The iso modes shade with the central-difference gradient: half a voxel
  // more apron along each index axis.
  bool gradients = false;
  // The cap of constantThicknessScale: kMaxThicknessScale with
  // --constant-thickness, else 1. The segment is then scaled by
  // k = 1 / max(|r·n|, 1 / cap): it reaches up to cap times further
  // sideways, but never further than front/back along the frame normal n,
  // which keeps the set a slab (another kind of scaling is not covered).
  double thicknessScaleMax = 1.0;
  // Extra physical margin around the sampled region (mm); may be negative
  // (tests use that to shrink the set).
  double marginMm = 0.0;
  // Slab offsets (spec §2, t in [offset - front, offset + back]): per vertex,
  // one per shell vertex or empty (none); the caller keeps the data alive.
  // offsetMax widens every vertex's offset by ±offsetMax on top (e.g. while
  // the user steps it).
  std::span<const double> offsets;
  double offsetMax = 0.0;
  // Slack in index units around every sample, for the GPU's float positions
  // (a 16k-voxel axis rounds to about 1e-3 voxels).
  double slackVoxels = 1e-2;
  // A face whose radius varies by more than this (mm; <= 0: half the minimum
  // spacing) is split so that each piece takes its own largest radius.
  double radiusTolerance = 0.0;
  int threads = 0;  // 0: hardware concurrency

  // Gradients for the iso modes, the constant-thickness cap when it is on.
  static ResidencyParams forRender(const RenderParams& p);
};

// Counts of a set, for the streaming budget.
struct ResidencyStats {
  std::uint64_t bricks = 0;       // in the set
  std::uint64_t totalBricks = 0;  // of the level
  double fraction = 0.0;          // bricks / totalBricks
  std::uint64_t voxels = 0;       // voxels of the level inside those bricks (edge bricks partial)
  std::uint64_t bytes = 0;  // bricks * brickSize^3 * bytesPerVoxel: as a brick cache holds them
};

// A set of bricks of one level: brick (bx, by, bz) covers the voxels
// [b * brickSize, (b + 1) * brickSize) ∩ [0, dims). Stored as sorted, unique
// 64-bit keys (x fastest), so a set is as small as its bricks whatever the
// level's size; mask() gives the dense form for small grids.
class BrickSet {
 public:
  BrickSet() = default;
  BrickSet(glm::ivec3 dims, int brickSize);  // empty
  static BrickSet all(glm::ivec3 dims, int brickSize);
  // keys in any order, duplicates allowed; each < totalBricks() (CHECKed).
  static BrickSet fromKeys(glm::ivec3 dims, int brickSize, std::vector<std::uint64_t> keys);

  glm::ivec3 dims() const { return dims_; }
  int brickSize() const { return brickSize_; }
  glm::ivec3 grid() const { return grid_; }  // bricks along x, y, z
  std::uint64_t totalBricks() const { return std::uint64_t(grid_.x) * grid_.y * grid_.z; }
  std::size_t size() const { return keys_.size(); }
  bool empty() const { return keys_.empty(); }
  const std::vector<std::uint64_t>& keys() const { return keys_; }

  std::uint64_t key(glm::ivec3 b) const {
    return (std::uint64_t(b.z) * std::uint64_t(grid_.y) + std::uint64_t(b.y)) *
               std::uint64_t(grid_.x) +
           std::uint64_t(b.x);
  }
  glm::ivec3 brick(std::uint64_t key) const;
  bool contains(glm::ivec3 b) const;
  // The voxels [lo, hi) brick b covers.
  glm::ivec3 voxelLo(glm::ivec3 b) const { return b * brickSize_; }
  glm::ivec3 voxelHi(glm::ivec3 b) const { return glm::min((b + 1) * brickSize_, dims_); }
  // Whether voxel (i, j, k) lies in a brick of the set.
  bool containsVoxel(glm::ivec3 v) const { return contains(v / brickSize_); }

  // One byte per brick of the grid (x fastest), 1 where resident.
  std::vector<std::uint8_t> mask() const;
  // Both on the same grid (CHECKed).
  BrickSet united(const BrickSet& other) const;
  bool includes(const BrickSet& other) const;  // other ⊆ this
  ResidencyStats stats(std::size_t bytesPerVoxel) const;

  bool operator==(const BrickSet&) const = default;

 private:
  glm::ivec3 dims_{0};
  int brickSize_ = 1;
  glm::ivec3 grid_{0};
  std::vector<std::uint64_t> keys_;
};

// The geometry of an in-core volume as a level (chunk = brickGrid's bricks).
SourceLevel sourceLevelOf(const Volume& volume, int chunk = 16);

// The thin view's set: every brick holding a voxel that a sample of any
// fragment of M_flat can read, for any camera. Conservative (never misses a
// read voxel) and tight: each face (split where its reach varies by more
// than radiusTolerance) is tested against each brick exactly, the distance
// from the brick's sample box to the triangle against the reach, so the set
// is the shell's, not its bounding box's. Looser only by the gradient's
// apron taken as a cube (exactly it is three crossed boxes: at most half a
// voxel at a brick's edges) and, with constant thickness, by the angle the
// frame normals make with a piece's mean normal. Faces with a non-finite
// vertex add no brick (the renderer's proxy never hits them).
BrickSet shellBricks(const Shell& shell, const ResidencyParams& params, const SourceLevel& level,
                     int brickSize);

// The classical view's set with a crop box (physical, axis-aligned): the
// bricks read by samples inside box ∩ the level's box (gradients, margin and
// slack from params).
BrickSet boxBricks(const Box& box, const ResidencyParams& params, const SourceLevel& level,
                   int brickSize);

// How far from M_curv a sample can lie (mm): the largest segment reach over
// the vertices, scaled and with the margin.
double shellReach(const Shell& shell, const ResidencyParams& params);

// A set of one level mapped onto another (a coarser level of the same
// source) by physical coordinates: the bricks of `level` read by any sample
// that the fine set covers (gradients and slack from params). Where the
// other level's box reaches beyond the fine one's (by half a voxel or so,
// as pyramids are made), a fine brick on that face covers 2 reachMm
// (shellReach; a segment's length) around it, out to the other box: segments
// that meet the fine box are covered, one lying wholly in that overhang is
// not. Cheap; shellBricks on the coarse level directly is tighter and exact.
BrickSet levelBricks(const BrickSet& fine, const SourceLevel& fineLevel,
                     const ResidencyParams& params, const SourceLevel& level, int brickSize,
                     double reachMm);

}  // namespace thinvol
