#include "scene/Volume.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "scene/Check.hpp"

namespace thinvol {

std::string_view toString(VoxelType type) {
  switch (type) {
    case VoxelType::U8:
      return "uint8";
    case VoxelType::I16:
      return "int16";
    case VoxelType::U16:
      return "uint16";
    case VoxelType::F32:
      return "float32";
  }
  return "?";
}

std::size_t bytesPerVoxel(VoxelType type) {
  switch (type) {
    case VoxelType::U8:
      return 1;
    case VoxelType::I16:
      return 2;
    case VoxelType::U16:
      return 2;
    case VoxelType::F32:
      return 4;
  }
  return 1;
}

Volume::Volume(glm::ivec3 dims, VoxelType type) : dims_(dims), type_(type) {
  CHECK(dims.x > 0 && dims.y > 0 && dims.z > 0);
  data_.assign(voxelCount() * bytesPerVoxel(type), std::byte{0});
  updateMatrices();
}

void Volume::setOrigin(glm::dvec3 o) {
  CHECK(std::isfinite(o.x) && std::isfinite(o.y) && std::isfinite(o.z));
  origin_ = o;
}

void Volume::setSpacing(glm::dvec3 s) {
  CHECK(s.x > 0 && s.y > 0 && s.z > 0 && std::isfinite(s.x) && std::isfinite(s.y) &&
        std::isfinite(s.z));
  spacing_ = s;
  updateMatrices();
}

void Volume::setDirection(const glm::dmat3& d) {
  CHECK(std::abs(glm::determinant(d)) > 1e-12);
  direction_ = d;
  updateMatrices();
}

void Volume::updateMatrices() {
  m_ = direction_ * glm::dmat3(glm::dvec3(spacing_.x, 0, 0), glm::dvec3(0, spacing_.y, 0),
                               glm::dvec3(0, 0, spacing_.z));
  mInv_ = glm::inverse(m_);
}

glm::dvec3 Volume::indexToPhysical(glm::dvec3 index) const {
  return origin_ + m_ * index;
}
glm::dvec3 Volume::physicalToIndex(glm::dvec3 physical) const {
  return mInv_ * (physical - origin_);
}

glm::dvec3 Volume::center() const {
  return indexToPhysical(0.5 * glm::dvec3(dims_ - glm::ivec3(1)));
}

double Volume::minSpacing() const {
  return std::min({spacing_.x, spacing_.y, spacing_.z});
}

namespace {

template <class T>
inline double load(const std::byte* base, std::size_t i) {
  T v;
  std::memcpy(&v, base + i * sizeof(T), sizeof(T));
  return double(v);
}

template <class T>
inline void store(std::byte* base, std::size_t i, double v) {
  T out;
  if constexpr (std::is_floating_point_v<T>) {
    out = T(v);
  } else {
    double lo = double(std::numeric_limits<T>::min()), hi = double(std::numeric_limits<T>::max());
    out = std::isnan(v) ? T(0) : T(std::clamp(std::round(v), lo, hi));  // NaN has no integer
  }
  std::memcpy(base + i * sizeof(T), &out, sizeof(T));
}

// Trilinear interpolation with clamp-to-edge, templated on the voxel type so
// the inner fetches have no type switch.
template <class T>
double trilinear(const std::byte* base, glm::ivec3 d, glm::dvec3 p) {
  p = glm::clamp(p, glm::dvec3(0.0), glm::dvec3(d - glm::ivec3(1)));
  glm::ivec3 i0 = glm::min(glm::ivec3(glm::floor(p)), d - glm::ivec3(1));
  glm::ivec3 i1 = glm::min(i0 + glm::ivec3(1), d - glm::ivec3(1));
  glm::dvec3 f = p - glm::dvec3(i0);
  const std::size_t sx = 1, sy = std::size_t(d.x), sz = std::size_t(d.x) * d.y;
  auto at = [&](int x, int y, int z) { return load<T>(base, x * sx + y * sy + z * sz); };
  double c00 = at(i0.x, i0.y, i0.z) * (1 - f.x) + at(i1.x, i0.y, i0.z) * f.x;
  double c10 = at(i0.x, i1.y, i0.z) * (1 - f.x) + at(i1.x, i1.y, i0.z) * f.x;
  double c01 = at(i0.x, i0.y, i1.z) * (1 - f.x) + at(i1.x, i0.y, i1.z) * f.x;
  double c11 = at(i0.x, i1.y, i1.z) * (1 - f.x) + at(i1.x, i1.y, i1.z) * f.x;
  double c0 = c00 * (1 - f.y) + c10 * f.y;
  double c1 = c01 * (1 - f.y) + c11 * f.y;
  return c0 * (1 - f.z) + c1 * f.z;
}

}  // namespace

double Volume::voxel(int i, int j, int k) const {
  std::size_t li = linearIndex(i, j, k);
  switch (type_) {
    case VoxelType::U8:
      return load<std::uint8_t>(data_.data(), li);
    case VoxelType::I16:
      return load<std::int16_t>(data_.data(), li);
    case VoxelType::U16:
      return load<std::uint16_t>(data_.data(), li);
    case VoxelType::F32:
      return load<float>(data_.data(), li);
  }
  return 0.0;
}

void Volume::setVoxel(int i, int j, int k, double v) {
  std::size_t li = linearIndex(i, j, k);
  switch (type_) {
    case VoxelType::U8:
      store<std::uint8_t>(data_.data(), li, v);
      break;
    case VoxelType::I16:
      store<std::int16_t>(data_.data(), li, v);
      break;
    case VoxelType::U16:
      store<std::uint16_t>(data_.data(), li, v);
      break;
    case VoxelType::F32:
      store<float>(data_.data(), li, v);
      break;
  }
}

double Volume::sampleIndex(glm::dvec3 index) const {
  switch (type_) {
    case VoxelType::U8:
      return trilinear<std::uint8_t>(data_.data(), dims_, index);
    case VoxelType::I16:
      return trilinear<std::int16_t>(data_.data(), dims_, index);
    case VoxelType::U16:
      return trilinear<std::uint16_t>(data_.data(), dims_, index);
    case VoxelType::F32:
      return trilinear<float>(data_.data(), dims_, index);
  }
  return 0.0;
}

glm::dvec3 Volume::gradientPhysical(glm::dvec3 p) const {
  // Central differences of the trilinear field, one voxel apart along each
  // index axis, then chain rule: grad_phys = M^{-T} grad_index.
  glm::dvec3 idx = physicalToIndex(p);
  glm::dvec3 g;
  for (int a = 0; a < 3; ++a) {
    glm::dvec3 h(0.0);
    h[a] = 0.5;
    g[a] = sampleIndex(idx + h) - sampleIndex(idx - h);
  }
  return glm::transpose(mInv_) * g;
}

void Volume::updateStatistics(int brickSize) {
  CHECK(brickSize > 0);
  if (empty()) return;
  std::size_t n = voxelCount();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::size_t nonFinite = 0;
  // Per-slice scan with a typed loop.
  auto scan = [&](auto tag) {
    using T = decltype(tag);
    const std::byte* base = data_.data();
    for (std::size_t i = 0; i < n; ++i) {
      double v = load<T>(base, i);
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      } else {
        ++nonFinite;
      }
    }
  };
  switch (type_) {
    case VoxelType::U8:
      scan(std::uint8_t{});
      break;
    case VoxelType::I16:
      scan(std::int16_t{});
      break;
    case VoxelType::U16:
      scan(std::uint16_t{});
      break;
    case VoxelType::F32:
      scan(float{});
      break;
  }
  if (!(lo <= hi)) lo = hi = 0.0;
  minValue_ = lo;
  maxValue_ = hi;
  nonFinite_ = nonFinite;

  BrickGrid& g = bricks_;
  g.brickSize = brickSize;
  g.count = (dims_ + glm::ivec3(brickSize - 1)) / brickSize;
  std::size_t nb = std::size_t(g.count.x) * g.count.y * g.count.z;
  g.minValue.assign(nb, std::numeric_limits<float>::infinity());
  g.maxValue.assign(nb, -std::numeric_limits<float>::infinity());
  // Each voxel contributes to its brick and to neighbours whose apron holds it.
  for (int k = 0; k < dims_.z; ++k) {
    int bz0 = std::max(0, (k - 1) / brickSize), bz1 = std::min(g.count.z - 1, (k + 1) / brickSize);
    for (int j = 0; j < dims_.y; ++j) {
      int by0 = std::max(0, (j - 1) / brickSize),
          by1 = std::min(g.count.y - 1, (j + 1) / brickSize);
      for (int i = 0; i < dims_.x; ++i) {
        float v = float(voxel(i, j, k));
        if (!std::isfinite(v)) continue;  // missing data bounds no sample
        int bx0 = std::max(0, (i - 1) / brickSize),
            bx1 = std::min(g.count.x - 1, (i + 1) / brickSize);
        for (int bz = bz0; bz <= bz1; ++bz)
          for (int by = by0; by <= by1; ++by)
            for (int bx = bx0; bx <= bx1; ++bx) {
              std::size_t b = g.index(bx, by, bz);
              g.minValue[b] = std::min(g.minValue[b], v);
              g.maxValue[b] = std::max(g.maxValue[b], v);
            }
      }
    }
  }
}

}  // namespace thinvol
