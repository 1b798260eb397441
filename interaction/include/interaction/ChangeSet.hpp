// ChangeSet: what one stroke (or one brush application) changed, per touched
// vertex, before and after. The renderer uploads only these vertices; undo
// swaps before and after (architecture sketch: Brush -> ChangeSet).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace thinvol::interaction {

// One vertex's values before and after. Values a tool did not touch are
// equal in before and after (curved positions of a ray-length tool, lengths
// of the vertex tool). Normals and frames are not stored: they are functions
// of M_curv's positions (spec §2) and are recomputed, bit for bit, by
// updateFramesAround (Tools.hpp).
struct VertexChange {
  std::uint32_t vertex = 0;
  double frontBefore = 0, frontAfter = 0;
  double backBefore = 0, backAfter = 0;
  glm::dvec3 curvedBefore{0.0}, curvedAfter{0.0};
  double offsetBefore = 0, offsetAfter = 0;  // the signed slab offset (Shell::offset)
};

struct ChangeSet {
  std::vector<VertexChange> changes;  // sorted by vertex, each vertex once
  bool movedVertices = false;         // M_curv positions changed (frames were recomputed)

  bool empty() const { return changes.empty(); }
  // Smallest range [first, last] of vertex indices touched (for range uploads
  // of front/back and positions). With movedVertices, normals and frames
  // changed on the wider frameRegion() of Tools.hpp.
  std::uint32_t firstVertex() const { return changes.empty() ? 0 : changes.front().vertex; }
  std::uint32_t lastVertex() const { return changes.empty() ? 0 : changes.back().vertex; }
  // Merges a later change set into this one (the stroke keeps the first
  // "before" and the last "after" of each vertex).
  // Precondition: both sorted by vertex, each vertex once (as applyTool
  // returns them).
  void merge(const ChangeSet& later);
  // Memory held, for UndoStack's bound: the struct plus the change storage.
  std::size_t bytes() const;
};

}  // namespace thinvol::interaction
