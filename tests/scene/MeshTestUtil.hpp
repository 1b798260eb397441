// Helpers shared by the mesh tests (MeshTest.cpp: files; MeshValidationTest.cpp:
// spec §2 validation and topology): a small grid disc, its bent copy, pairs,
// areas, and EXPECT_FAILS_WITH for one-line errors.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "scene/Mesh.hpp"

namespace thinvol::meshtest {

namespace fs = std::filesystem;

template <class T>
inline std::string messageOf(const Result<T>& r) {
  return r.ok() ? std::string("<ok>") : r.error().message();
}

// Loads a mesh file as both M_curv and M_flat.
inline Result<MeshPair> loadAsPair(const fs::path& file) {
  MeshPairLoadOptions options;
  options.flatPath = file;
  return loadMeshPair(file, options, nullptr);
}

#define EXPECT_FAILS_WITH(result, phrase)                                  \
  do {                                                                     \
    const auto& r_ = (result);                                             \
    ASSERT_FALSE(r_.ok()) << "expected an error containing: " << (phrase); \
    EXPECT_NE(r_.error().message().find(phrase), std::string::npos)        \
        << "message: " << r_.error().message();                            \
  } while (false)

inline bool contains(const std::vector<std::string>& lines, const std::string& phrase) {
  for (const std::string& l : lines)
    if (l.find(phrase) != std::string::npos) return true;
  return false;
}

// A 2x2-quad square grid in the xy-plane, faces CCW from +z: a disc.
struct Grid {
  std::vector<glm::dvec3> flat;
  std::vector<Face> faces;
};
inline Grid grid() {
  Grid g;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) g.flat.emplace_back(i, j, 0.0);
  for (std::uint32_t j = 0; j < 2; ++j)
    for (std::uint32_t i = 0; i < 2; ++i) {
      const std::uint32_t a = j * 3 + i, b = a + 1, c = a + 4, d = a + 3;
      g.faces.push_back({a, b, c});
      g.faces.push_back({a, c, d});
    }
  return g;
}

// A curved copy of the grid with coordinates that need more than float digits.
inline std::vector<glm::dvec3> bend(const std::vector<glm::dvec3>& flat) {
  std::vector<glm::dvec3> c;
  for (const glm::dvec3& p : flat)
    c.emplace_back(p.x * 1.2345678901234 + 100.0, p.y * 0.7654321, 0.3 * p.x * p.x - 0.25);
  return c;
}

inline MeshPair pairOf(std::vector<glm::dvec3> curved, std::vector<glm::dvec3> flat,
                std::vector<Face> faces) {
  MeshPair p;
  p.curved = std::move(curved);
  p.flat = std::move(flat);
  p.faces = std::move(faces);
  return p;
}

inline double area(const std::vector<glm::dvec3>& p, const std::vector<Face>& faces) {
  double a = 0.0;
  for (const Face& f : faces)
    a += 0.5 * glm::length(glm::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]));
  return a;
}

inline double signedXYArea(const std::vector<glm::dvec3>& p, const Face& f) {
  const glm::dvec3 e1 = p[f[1]] - p[f[0]], e2 = p[f[2]] - p[f[0]];
  return 0.5 * (e1.x * e2.y - e1.y * e2.x);
}

// Validates curved + flat sharing faces; curved is the bent grid unless given.
inline Result<void> validate(std::vector<glm::dvec3> flat, std::vector<Face> faces,
                      std::vector<std::string>* warnings = nullptr) {
  MeshPair p = pairOf(bend(flat), flat, std::move(faces));
  return validateMeshPair(p, "curved.obj", "flat.obj", warnings);
}

}  // namespace thinvol::meshtest
