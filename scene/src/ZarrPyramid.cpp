#include "ZarrPyramid.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace thinvol::zarr {

namespace {

template <class T>
T load(const std::byte* p, std::size_t i) {
  T v;
  std::memcpy(&v, p + i * sizeof(T), sizeof(T));
  return v;
}

template <class T>
void meanOfSlices(const std::byte* a, const std::byte* b, glm::ivec2 fine, std::byte* out) {
  const glm::ivec2 coarse = (fine + 1) / 2;
  for (int j = 0; j < coarse.y; ++j) {
    const std::size_t r0 = std::size_t(2 * j) * fine.x;
    const std::size_t r1 = std::size_t(std::min(2 * j + 1, fine.y - 1)) * fine.x;
    for (int i = 0; i < coarse.x; ++i) {
      const std::size_t i0 = std::size_t(2 * i), i1 = std::size_t(std::min(2 * i + 1, fine.x - 1));
      T v;
      if constexpr (std::is_floating_point_v<T>) {
        const double s = double(load<T>(a, r0 + i0)) + load<T>(a, r0 + i1) + load<T>(a, r1 + i0) +
                         load<T>(a, r1 + i1) + load<T>(b, r0 + i0) + load<T>(b, r0 + i1) +
                         load<T>(b, r1 + i0) + load<T>(b, r1 + i1);
        v = T(s / 8.0);
      } else {
        const std::int64_t s = std::int64_t(load<T>(a, r0 + i0)) + load<T>(a, r0 + i1) +
                               load<T>(a, r1 + i0) + load<T>(a, r1 + i1) + load<T>(b, r0 + i0) +
                               load<T>(b, r0 + i1) + load<T>(b, r1 + i0) + load<T>(b, r1 + i1);
        v = T((s + 4) >> 3);  // floor((s + 4) / 8): half up, negatives too
      }
      std::memcpy(out + (std::size_t(j) * coarse.x + i) * sizeof(T), &v, sizeof(T));
    }
  }
}

}  // namespace

void meanOfSlices(VoxelType t, const std::byte* a, const std::byte* b, glm::ivec2 fine,
                  std::byte* out) {
  switch (t) {
    case VoxelType::U8:
      return meanOfSlices<std::uint8_t>(a, b, fine, out);
    case VoxelType::U16:
      return meanOfSlices<std::uint16_t>(a, b, fine, out);
    case VoxelType::I16:
      return meanOfSlices<std::int16_t>(a, b, fine, out);
    case VoxelType::F32:
      return meanOfSlices<float>(a, b, fine, out);
  }
}

namespace {

// Eight values summed in meanOfSlices' order: slice a's (r0,i0), (r0,i1),
// (r1,i0), (r1,i1), then slice b's.
template <class T>
T mean8(const std::byte* p, const std::size_t (&at)[8]) {
  if constexpr (std::is_floating_point_v<T>) {
    double s = double(load<T>(p, at[0]));
    for (int k = 1; k < 8; ++k) s += load<T>(p, at[k]);
    return T(s / 8.0);
  } else {
    std::int64_t s = 0;
    for (int k = 0; k < 8; ++k) s += std::int64_t(load<T>(p, at[k]));
    return T((s + 4) >> 3);
  }
}

template <class T>
void meanOfBox(const std::byte* fine, glm::ivec3 fineDims, glm::ivec3 lo, glm::ivec3 hi,
               std::byte* out) {
  const glm::ivec3 flo = 2 * lo;
  const glm::ivec3 fsize = glm::min(2 * hi, fineDims) - flo;
  auto index = [&](int x, int y, int z) {
    return (std::size_t(z - flo.z) * std::size_t(fsize.y) + std::size_t(y - flo.y)) *
               std::size_t(fsize.x) +
           std::size_t(x - flo.x);
  };
  const glm::ivec3 size = hi - lo;
  for (int k = lo.z; k < hi.z; ++k) {
    const int z0 = 2 * k, z1 = std::min(2 * k + 1, fineDims.z - 1);
    for (int j = lo.y; j < hi.y; ++j) {
      const int y0 = 2 * j, y1 = std::min(2 * j + 1, fineDims.y - 1);
      for (int i = lo.x; i < hi.x; ++i) {
        const int x0 = 2 * i, x1 = std::min(2 * i + 1, fineDims.x - 1);
        const std::size_t at[8] = {index(x0, y0, z0), index(x1, y0, z0), index(x0, y1, z0),
                                   index(x1, y1, z0), index(x0, y0, z1), index(x1, y0, z1),
                                   index(x0, y1, z1), index(x1, y1, z1)};
        const T v = mean8<T>(fine, at);
        std::memcpy(out + ((std::size_t(k - lo.z) * size.y + std::size_t(j - lo.y)) * size.x +
                           std::size_t(i - lo.x)) *
                              sizeof(T),
                    &v, sizeof(T));
      }
    }
  }
}

}  // namespace

void meanOfBox(VoxelType t, const std::byte* fine, glm::ivec3 fineDims, glm::ivec3 lo,
               glm::ivec3 hi, std::byte* out) {
  switch (t) {
    case VoxelType::U8:
      return meanOfBox<std::uint8_t>(fine, fineDims, lo, hi, out);
    case VoxelType::U16:
      return meanOfBox<std::uint16_t>(fine, fineDims, lo, hi, out);
    case VoxelType::I16:
      return meanOfBox<std::int16_t>(fine, fineDims, lo, hi, out);
    case VoxelType::F32:
      return meanOfBox<float>(fine, fineDims, lo, hi, out);
  }
}

}  // namespace thinvol::zarr
