// Triangle meshes: M_curv and M_flat (spec §2), read through OpenMesh
// (OBJ, PLY, OFF, STL) and validated.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Result.hpp"

namespace thinvol {

using Face = std::array<std::uint32_t, 3>;

// A mesh as it is in the file: vertex order and face list exactly as stored.
struct RawMesh {
  std::vector<glm::dvec3> positions;
  std::vector<Face> faces;
  std::vector<glm::dvec2> uv;  // per vertex; empty when the file has none
};

// Reads OBJ, PLY, OFF or STL with OpenMesh's readers only, keeping every face
// as the reader delivers it (also those OpenMesh's own mesh would reject, so
// that validation can name the problem); OpenMesh's OBJ reader drops repeated
// indices within a face. Faces with more than three vertices are fanned.
// With wantUV, OBJ (vt) or PLY (u, v) texture coordinates are returned per
// vertex (an error if a vertex has two different UVs or none).
// Coordinates come through OpenMesh as float (about 1e-7 relative).
// STL has no vertex indices: OpenMesh merges corners by position, vertices
// are numbered by first use; a facet whose corners merge is dropped (an error
// for binary STL, where the file size shows it).
// Messages count vertices and faces from 0, except that an OBJ index is
// shown as written.
Result<RawMesh> readMesh(const std::filesystem::path& path, bool wantUV = false);

// Writes positions and faces (and per-vertex UVs, OBJ or PLY) through
// OpenMesh; the format follows the extension. Atomic (temp + rename).
// OpenMesh 9's writers store float precision (about 1e-7 relative); PLY and
// STL are written binary, OBJ and OFF as text.
Result<void> writeMesh(const std::filesystem::path& path, const std::vector<glm::dvec3>& positions,
                       const std::vector<Face>& faces, const std::vector<glm::dvec2>* uv = nullptr);

// Topology summary used by validation and `thinvol check`.
struct MeshTopology {
  std::size_t vertices = 0, edges = 0, faces = 0;
  std::size_t boundaryLoops = 0;
  std::size_t nonManifoldEdges = 0;     // used by > 2 faces, or twice in one direction
  std::size_t nonManifoldVertices = 0;  // vertices whose fan is not one disc/half-disc
  std::size_t isolatedVertices = 0;     // vertices used by no face
  long eulerCharacteristic = 0;         // V - E + F
};
// Faces with an index out of range or a repeated index are left out of all
// counts. Boundary loops that touch at a vertex count as one.
MeshTopology analyseTopology(std::size_t vertexCount, const std::vector<Face>& faces);

enum class MeshUnits { Physical, Voxel };

struct MeshPair {
  std::vector<glm::dvec3> curved;  // M_curv, physical (mm)
  std::vector<glm::dvec3> flat;    // M_flat, z == 0, faces CCW seen from +z
  std::vector<Face> faces;         // shared by both
};

struct MeshPairLoadOptions {
  std::optional<std::filesystem::path> flatPath;  // absent: flatFromUV must be set
  bool flatFromUV = false;  // M_flat from the curved OBJ's UVs, scaled to M_curv's area
};

// Validates spec §2 and makes M_flat conform: same vertex count, identical
// face lists, finite coordinates, manifold, one boundary loop and Euler
// characteristic 1 (a disc), no unused vertices, a flat mesh with non-zero
// area that is planar (a flat mesh off the xy-plane is rotated into it by a
// best-fit plane, with a warning; then its faces are made CCW from +z by
// mirroring if needed, with a warning). Each failure is one distinct message.
// curvedName / flatName are used in messages (usually the file paths).
Result<void> validateMeshPair(MeshPair& pair, const std::string& curvedName,
                              const std::string& flatName, std::vector<std::string>* warnings);

// Faces of M_flat whose interiors overlap (a flattening that folds over or
// wraps onto itself): the thin view shows one of them per pixel, the one
// with the higher face index on the GPU (primitive order) and on the CPU
// (TriangleBvh breaks ties of equal t by it). Edges and corners shared or
// touching do not count. pairs is capped at maxPairs (then capped = true).
struct FlatOverlap {
  std::uint64_t pairs = 0;  // overlapping face pairs
  std::uint64_t faces = 0;  // faces in at least one of them
  bool capped = false;
};
FlatOverlap flatOverlaps(const MeshPair& mesh, std::uint64_t maxPairs = 1000000);

// Reads both meshes and validates them.
Result<MeshPair> loadMeshPair(const std::filesystem::path& curvedPath,
                              const MeshPairLoadOptions& options,
                              std::vector<std::string>* warnings);

}  // namespace thinvol
