// Checks of mesh files made before OpenMesh reads them (MeshIO.cpp): what
// its readers crash on or read past unseen. Private to scene.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "scene/Result.hpp"

namespace thinvol::detail {

// A PLY header, line by line, before OpenMesh's reader (which crashes on a
// property before any element, e.g. after a damaged "element" keyword):
// "ply", a format line (ascii or binary, 1.0), then only comment,
// obj_info, element NAME COUNT (COUNT at most the file's size),
// property TYPE NAME and property list TYPE TYPE NAME with PLY's types,
// end_header within 1 MiB; a vertex element with x, y and z.
Result<void> guardPlyHeader(const std::filesystem::path& path, std::uintmax_t fileSize);

// An OFF file before OpenMesh's reader, which takes a face's corner count
// as it stands (4294967295: 4e9 vertex handles pushed, memory runs out):
// the header keyword alone on its line (binary OFF is refused), the counts
// on a later line (each at most the file's size), then the vertex lines, then each face line's count n must
// be 3 .. the numbers on its line after n.
Result<void> guardOffFile(const std::filesystem::path& path, std::uintmax_t fileSize);

// The vertex and face lines of an OBJ, before OpenMesh's reader: how many
// vertex lines ("v x y z [w]"), the first that is not three finite numbers
// (OpenMesh skips such a line, and every later face index shifts), and the
// first face line ("f ...") that is not three or more corners of the form
// v, v/t, v//n or v/t/n with non-zero integer indices (OpenMesh's reader
// asserts on some, e.g. "f /1 2/2 x": abort()).
struct ObjVertexLines {
  std::uint64_t count = 0;
  std::optional<std::uint64_t> firstBadLine;  // 1-based: a vertex line
  std::optional<std::uint64_t> firstBadFace;  // 1-based: a face line
  // 1-based: a line holding a control byte other than tab and CR (OpenMesh
  // splits at any whitespace, \v and \f too: "f\v..." is a face to it).
  std::optional<std::uint64_t> firstControl;
};
ObjVertexLines scanObjVertexLines(const std::filesystem::path& path);

}  // namespace thinvol::detail
