// Phantoms built once per test binary, and the folder failing image tests
// write their actual and diff images into.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "scene/Camera.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::test {

inline const Phantom& cachedPhantom(const std::string& name) {
  static std::map<std::string, Phantom> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, std::move(makePhantom(name).value())).first;
  return it->second;
}

// src's grid and placement as `type`, voxel (x, y, z) = f(x, y, z, src's
// value), statistics updated.
template <class F>
Volume retypedVolume(const Volume& src, VoxelType type, F f) {
  const glm::ivec3 d = src.dims();
  Volume v(d, type);
  v.setOrigin(src.origin());
  v.setSpacing(src.spacing());
  v.setDirection(src.direction());
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x) v.setVoxel(x, y, z, f(x, y, z, src.voxel(x, y, z)));
  v.updateStatistics();
  return v;
}

inline std::filesystem::path testOutputDir() {
  const char* d = std::getenv("THINVOL_TEST_OUTPUT_DIR");
  std::filesystem::path p =
      d ? std::filesystem::path(d) : std::filesystem::temp_directory_path() / "thinvol-test-output";
  std::filesystem::create_directories(p);
  return p;
}

// The classical view the golden images and the GPU tests use: perspective,
// from the front-left-top, the whole volume box in view, 96 x 72.
inline Camera classicalTestCamera(const Volume& v) {
  glm::dvec3 a = v.indexToPhysical(glm::dvec3(0.0));
  glm::dvec3 b = v.indexToPhysical(glm::dvec3(v.dims() - glm::ivec3(1)));
  Camera cam;
  cam.width = 96;
  cam.height = 72;
  cam.target = 0.5 * (a + b);
  cam.eye = cam.target + 1.9 * glm::length(b - a) * glm::normalize(glm::dvec3(0.55, -1.0, 0.45));
  cam.up = {0, 0, 1};
  cam.fovYDegrees = 35;
  return cam;
}

}  // namespace thinvol::test
