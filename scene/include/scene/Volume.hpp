// Volume: a scalar voxel grid with ITK's physical space (spec §2).
// A voxel with index (i,j,k) sits at origin + D * diag(spacing) * (i,j,k);
// voxel centres are at integer indices. Values are kept in their stored type
// (uint8/int16/uint16/float32) and read as double.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

namespace thinvol {

enum class VoxelType : std::uint8_t { U8, I16, U16, F32 };

std::string_view toString(VoxelType type);  // "uint8", "int16", "uint16", "float32"
std::size_t bytesPerVoxel(VoxelType type);

// Coarse min/max grid for empty-space skipping. Brick (bx,by,bz) covers the
// voxels [b*size - 1, (b+1)*size] (one voxel of apron on each side, clamped),
// so its range bounds every trilinear sample whose cell starts inside it.
struct BrickGrid {
  int brickSize = 16;
  glm::ivec3 count{0};
  std::vector<float> minValue;  // count.x*count.y*count.z, x fastest
  std::vector<float> maxValue;

  std::size_t index(int bx, int by, int bz) const {
    return (std::size_t(bz) * count.y + by) * count.x + bx;
  }
};

class Volume {
 public:
  Volume() = default;
  // Allocates dims.x*dims.y*dims.z zero voxels. Callers that take sizes from
  // files check them against a memory budget first (VolumeIO).
  Volume(glm::ivec3 dims, VoxelType type);

  glm::ivec3 dims() const { return dims_; }
  VoxelType type() const { return type_; }
  std::size_t voxelCount() const { return std::size_t(dims_.x) * dims_.y * dims_.z; }
  std::size_t byteSize() const { return data_.size(); }
  bool empty() const { return data_.empty(); }

  std::span<std::byte> bytes() { return data_; }
  std::span<const std::byte> bytes() const { return data_; }

  // Physical space.
  glm::dvec3 origin() const { return origin_; }
  glm::dvec3 spacing() const { return spacing_; }
  glm::dmat3 direction() const { return direction_; }  // columns are the axes
  void setOrigin(glm::dvec3 o);
  void setSpacing(glm::dvec3 s);  // CHECKs positive, finite
  void setDirection(const glm::dmat3& d);
  glm::dvec3 indexToPhysical(glm::dvec3 index) const;
  glm::dvec3 physicalToIndex(glm::dvec3 physical) const;
  glm::dmat3 indexToPhysicalLinear() const { return m_; }  // D * diag(spacing)
  glm::dvec3 center() const;  // physical position of the centre of the index box
  double minSpacing() const;

  // Voxel access by integer index (no bounds clamping; CHECKed in debug).
  std::size_t linearIndex(int i, int j, int k) const {
    return (std::size_t(k) * dims_.y + j) * dims_.x + i;
  }
  double voxel(int i, int j, int k) const;
  // Stores v converted to the voxel type (rounded and clamped for integers).
  void setVoxel(int i, int j, int k, double v);

  // Trilinear interpolation at a continuous index, clamped to the edge voxels.
  double sampleIndex(glm::dvec3 index) const;
  double samplePhysical(glm::dvec3 p) const { return sampleIndex(physicalToIndex(p)); }
  // Gradient of the trilinear field by central differences, in value / mm,
  // in physical axes.
  glm::dvec3 gradientPhysical(glm::dvec3 p) const;

  // Value range (of the finite voxels), the count of non-finite ones (NaN,
  // +-Inf: missing data, docs/formats.md) and the brick grid (whose ranges
  // skip them too); recompute after writing voxels.
  void updateStatistics(int brickSize = 16);
  std::pair<double, double> valueRange() const { return {minValue_, maxValue_}; }
  std::size_t nonFiniteCount() const { return nonFinite_; }
  const BrickGrid& bricks() const { return bricks_; }

 private:
  glm::ivec3 dims_{0};
  VoxelType type_ = VoxelType::U8;
  std::vector<std::byte> data_;
  glm::dvec3 origin_{0.0};
  glm::dvec3 spacing_{1.0};
  glm::dmat3 direction_{1.0};
  glm::dmat3 m_{1.0};     // D * diag(spacing)
  glm::dmat3 mInv_{1.0};  // its inverse
  double minValue_ = 0.0;
  double maxValue_ = 0.0;
  std::size_t nonFinite_ = 0;
  BrickGrid bricks_;

  void updateMatrices();
};

}  // namespace thinvol
