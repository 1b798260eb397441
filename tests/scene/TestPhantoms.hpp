// Phantoms built once per test binary, and the folder failing image tests
// write their actual and diff images into.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "scene/Phantoms.hpp"

namespace thinvol::test {

inline const Phantom& cachedPhantom(const std::string& name) {
  static std::map<std::string, Phantom> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, std::move(makePhantom(name).value())).first;
  return it->second;
}

inline std::filesystem::path testOutputDir() {
  const char* d = std::getenv("THINVOL_TEST_OUTPUT_DIR");
  std::filesystem::path p =
      d ? std::filesystem::path(d) : std::filesystem::temp_directory_path() / "thinvol-test-output";
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace thinvol::test
