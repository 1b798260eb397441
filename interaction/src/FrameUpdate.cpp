// Incremental normals and frames after vertex moves (issue 4 item 2): only
// the 2-ring of the moved vertices can change, and recomputing exactly those
// with scene's own per-vertex functions gives the full recompute bit for bit.
#include <algorithm>

#include "interaction/Tools.hpp"
#include "scene/Check.hpp"

namespace thinvol::interaction {

namespace {

void sortUnique(std::vector<std::uint32_t>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

// Adds the 1-rings of `set` to it.
std::vector<std::uint32_t> withRings(const Adjacency& adj, const std::vector<std::uint32_t>& set) {
  std::vector<std::uint32_t> out(set);
  for (std::uint32_t v : set) out.insert(out.end(), adj.ringBegin(v), adj.ringEnd(v));
  sortUnique(out);
  return out;
}

// Everything a full recompute counts that involves the region: the zero-area
// faces among `faces` and the fallbacks of the region's normals and frames.
// When `write`, the normals and frames are stored in the shell as well.
FallbackCounts recomputeRegion(Shell& shell, const std::vector<std::uint32_t>& region,
                               const std::vector<std::uint32_t>& faces, bool write) {
  FallbackCounts counts;
  const auto& pos = shell.mesh.curved;
  for (std::uint32_t f : faces) {
    const Face& fc = shell.mesh.faces[f];
    if (faceDegenerate(pos[fc[0]], pos[fc[1]], pos[fc[2]], shell.tolerances))
      counts.add(Fallback::ZeroAreaFace);
  }
  // A frame reads only its own vertex's normal, so per vertex the normal and
  // then the frame can be computed in one pass.
  for (std::uint32_t v : region) {
    glm::dvec3 n =
        vertexNormal(v, pos, shell.mesh.faces, shell.adjacency, counts, shell.tolerances);
    Frame fr = vertexFrame(v, shell.mesh, shell.adjacency, n, counts, shell.tolerances);
    if (write) {
      shell.normals[v] = n;
      shell.frames[v] = fr;
    }
  }
  return counts;
}

void checkShape(const Shell& shell, const std::vector<std::uint32_t>& moved) {
  CHECK(shell.normals.size() == shell.vertexCount() && shell.frames.size() == shell.vertexCount());
  CHECK(shell.adjacency.vertexCount() == shell.vertexCount());
  for (std::uint32_t v : moved) CHECK(v < shell.vertexCount());
}

}  // namespace

std::vector<std::uint32_t> frameRegion(const Shell& shell,
                                       const std::vector<std::uint32_t>& moved) {
  std::vector<std::uint32_t> seed(moved);
  sortUnique(seed);
  return withRings(shell.adjacency, withRings(shell.adjacency, seed));
}

void updateFramesAround(Shell& shell, const std::vector<std::uint32_t>& moved) {
  checkShape(shell, moved);
  recomputeRegion(shell, frameRegion(shell, moved), {}, true);
}

void updateFramesAround(Shell& shell, const std::vector<std::uint32_t>& moved,
                        const std::vector<glm::dvec3>& previousPositions) {
  checkShape(shell, moved);
  CHECK(previousPositions.size() == moved.size());
  if (moved.empty()) return;
  std::vector<std::uint32_t> region = frameRegion(shell, moved);
  // Only faces with a moved corner change shape.
  std::vector<std::uint32_t> faces;
  for (std::uint32_t v : moved)
    faces.insert(faces.end(), shell.adjacency.facesBegin(v), shell.adjacency.facesEnd(v));
  sortUnique(faces);

  // What the old positions contributed to the counts: put them back for a
  // counting pass, then restore the new ones. (A vertex listed twice in
  // `moved` gets its first previous position, as the restore order is
  // reversed.)
  auto& pos = shell.mesh.curved;
  std::vector<glm::dvec3> current(moved.size());
  for (std::size_t i = moved.size(); i-- > 0;) {
    current[i] = pos[moved[i]];
    pos[moved[i]] = previousPositions[i];
  }
  FallbackCounts before = recomputeRegion(shell, region, faces, false);
  for (std::size_t i = 0; i < moved.size(); ++i) pos[moved[i]] = current[i];
  FallbackCounts after = recomputeRegion(shell, region, faces, true);

  for (int k = 0; k < kFallbackCount; ++k) {
    // Saturating: counts that did not come from a full recompute (a shell
    // edited without this overload) must not wrap around.
    std::uint64_t& n = shell.fallbacks.n[std::size_t(k)];
    n = (n >= before.n[std::size_t(k)] ? n - before.n[std::size_t(k)] : 0) +
        after.n[std::size_t(k)];
  }
}

}  // namespace thinvol::interaction
