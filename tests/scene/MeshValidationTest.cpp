// Spec §2 validation of a mesh pair and the topology counts (the files
// themselves: MeshTest.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "MeshTestUtil.hpp"
#include "scene/Mesh.hpp"

namespace thinvol {
namespace {

using namespace meshtest;

TEST(MeshValidation, NonFiniteCoordinate) {
  Grid g = grid();
  MeshPair p = pairOf(bend(g.flat), g.flat, g.faces);
  p.flat[5].x = std::numeric_limits<double>::infinity();
  EXPECT_FAILS_WITH(validateMeshPair(p, "c.obj", "f.obj", nullptr),
                    "f.obj: vertex 5 has a non-finite coordinate");
}

TEST(MeshValidation, ClosedMesh) {
  const std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  EXPECT_FAILS_WITH(validate(p, {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}}),
                    "mesh is closed: a disc needs one boundary loop");
}

TEST(MeshValidation, NonManifoldEdge) {
  // Three triangles on the edge (0, 1): a fin.
  const std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  EXPECT_FAILS_WITH(validate(p, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}),
                    "non-manifold edge (0, 1): it is used by 3 faces");
}

TEST(MeshValidation, InconsistentOrientation) {
  const std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  EXPECT_FAILS_WITH(validate(p, {{0, 1, 2}, {1, 2, 3}}),
                    "edge (1, 2) is used twice in the same direction");
}

TEST(MeshValidation, NonManifoldVertex) {
  // Two triangles touching at vertex 2 only (a bow tie).
  const std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 1, 0}, {2, 2, 0}};
  EXPECT_FAILS_WITH(validate(p, {{0, 1, 2}, {2, 3, 4}}),
                    "non-manifold vertex 2: its faces do not form a single fan");
}

TEST(MeshValidation, TwoBoundaryLoops) {
  // A square annulus: outer 0-3, inner 4-7.
  const std::vector<glm::dvec3> p = {{0, 0, 0}, {3, 0, 0}, {3, 3, 0}, {0, 3, 0},
                                     {1, 1, 0}, {2, 1, 0}, {2, 2, 0}, {1, 2, 0}};
  std::vector<Face> faces;
  for (std::uint32_t i = 0; i < 4; ++i) {
    const std::uint32_t j = (i + 1) % 4;
    faces.push_back({i, j, j + 4});
    faces.push_back({i, j + 4, i + 4});
  }
  EXPECT_FAILS_WITH(validate(p, faces), "mesh has 2 boundary loops: a disc needs one");
}

TEST(MeshValidation, EulerCharacteristic) {
  // A disc and, apart from it, a closed tetrahedron: one boundary loop, chi = 1 + 2.
  Grid g = grid();
  std::vector<glm::dvec3> p = g.flat;
  for (const glm::dvec3 q : {glm::dvec3(5, 5, 0), {6, 5, 0}, {5, 6, 0}, {5, 5, 1}}) p.push_back(q);
  std::vector<Face> faces = g.faces;
  for (const Face f : {Face{9, 11, 10}, Face{9, 10, 12}, Face{10, 11, 12}, Face{9, 12, 11}})
    faces.push_back(f);
  EXPECT_FAILS_WITH(validate(p, faces), "Euler characteristic is 3: a disc has 1");
}

TEST(MeshValidation, UnusedVertex) {
  Grid g = grid();
  g.flat.emplace_back(7, 7, 0);
  EXPECT_FAILS_WITH(validate(g.flat, g.faces), "vertex 9 is used by no face (1 unused vertices)");
}

TEST(MeshValidation, CollinearFlatMesh) {
  Grid g = grid();
  MeshPair p = pairOf(bend(g.flat), g.flat, g.faces);
  for (glm::dvec3& q : p.flat) q = glm::dvec3(q.x + 3 * q.y, 2 * (q.x + 3 * q.y), 0);
  EXPECT_FAILS_WITH(validateMeshPair(p, "c.obj", "f.obj", nullptr),
                    "M_flat is degenerate: its vertices are collinear");
}

TEST(MeshValidation, NonPlanarFlatMesh) {
  Grid g = grid();
  MeshPair p = pairOf(bend(g.flat), g.flat, g.faces);
  p.flat[4].z = 0.01;
  EXPECT_FAILS_WITH(validateMeshPair(p, "c.obj", "f.obj", nullptr), "M_flat is not planar");
}

TEST(MeshValidation, FlatMeshInAnotherPlaneIsRotated) {
  Grid g = grid();
  MeshPair p = pairOf(bend(g.flat), g.flat, g.faces);
  // Tilt the grid out of xy and lift it.
  const glm::dvec3 axis = glm::normalize(glm::dvec3(1, 2, 0.5));
  const double angle = 1.1;
  for (glm::dvec3& q : p.flat) {
    q = q * std::cos(angle) + glm::cross(axis, q) * std::sin(angle) +
        axis * glm::dot(axis, q) * (1 - std::cos(angle));
    q += glm::dvec3(0.5, -2, 10);
  }
  const double before = area(p.flat, p.faces);
  std::vector<std::string> warnings;
  Result<void> r = validateMeshPair(p, "c.obj", "f.obj", &warnings);
  ASSERT_TRUE(r.ok()) << messageOf(r);
  EXPECT_TRUE(
      contains(warnings, "M_flat is not in the xy-plane; rotated into it by its best-fit plane"));
  for (const glm::dvec3& q : p.flat) EXPECT_EQ(q.z, 0.0);
  EXPECT_NEAR(area(p.flat, p.faces), before, 1e-12 * before);
  for (const Face& f : p.faces) EXPECT_GT(signedXYArea(p.flat, f), 0.0);
  // Rigid: distances kept.
  EXPECT_NEAR(glm::length(p.flat[8] - p.flat[0]), std::sqrt(8.0), 1e-12);
}

TEST(MeshValidation, ClockwiseFlatMeshIsMirrored) {
  Grid g = grid();
  MeshPair p = pairOf(bend(g.flat), g.flat, g.faces);
  for (glm::dvec3& q : p.flat) q.y = -q.y;
  std::vector<std::string> warnings;
  Result<void> r = validateMeshPair(p, "c.obj", "f.obj", &warnings);
  ASSERT_TRUE(r.ok()) << messageOf(r);
  EXPECT_TRUE(contains(warnings, "M_flat faces are clockwise seen from +z; mirrored"));
  for (const Face& f : p.faces) EXPECT_GT(signedXYArea(p.flat, f), 0.0);
}

TEST(MeshValidation, FoldedFlatMesh) {
  Grid g = grid();
  g.flat[4] = {2.5, 2.5, 0};  // the centre pulled past the corner folds faces over
  EXPECT_FAILS_WITH(validate(g.flat, g.faces), "flipped faces (folded parameterisation)");
}

TEST(MeshTopology, CountsForDiscTetrahedronAndBowTie) {
  const Grid g = grid();
  MeshTopology disc = analyseTopology(g.flat.size(), g.faces);
  EXPECT_EQ(disc.vertices, 9u);
  EXPECT_EQ(disc.edges, 16u);
  EXPECT_EQ(disc.faces, 8u);
  EXPECT_EQ(disc.boundaryLoops, 1u);
  EXPECT_EQ(disc.nonManifoldEdges, 0u);
  EXPECT_EQ(disc.nonManifoldVertices, 0u);
  EXPECT_EQ(disc.isolatedVertices, 0u);
  EXPECT_EQ(disc.eulerCharacteristic, 1);

  MeshTopology tet = analyseTopology(5, {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}});
  EXPECT_EQ(tet.boundaryLoops, 0u);
  EXPECT_EQ(tet.isolatedVertices, 1u);
  EXPECT_EQ(tet.eulerCharacteristic, 3);  // 2 for the sphere, 1 for the lone vertex

  MeshTopology bowTie = analyseTopology(5, {{0, 1, 2}, {2, 3, 4}});
  EXPECT_EQ(bowTie.nonManifoldVertices, 1u);
  EXPECT_EQ(bowTie.nonManifoldEdges, 0u);

  MeshTopology fin = analyseTopology(5, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  EXPECT_EQ(fin.nonManifoldEdges, 1u);
}

}  // namespace
}  // namespace thinvol
