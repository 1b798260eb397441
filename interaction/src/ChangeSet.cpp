// Merging per-application change sets into one stroke (spec §4: undo works
// at stroke granularity). Both lists are sorted by vertex, so a single merge
// pass keeps the result sorted with each vertex once.
#include "interaction/ChangeSet.hpp"

#include "scene/Check.hpp"

namespace thinvol::interaction {

void ChangeSet::merge(const ChangeSet& later) {
  movedVertices = movedVertices || later.movedVertices;
  if (later.changes.empty()) return;
  if (changes.empty()) {
    changes = later.changes;
    return;
  }
  std::vector<VertexChange> out;
  out.reserve(changes.size() + later.changes.size());
  std::size_t i = 0, j = 0;
  while (i < changes.size() || j < later.changes.size()) {
    if (j == later.changes.size() ||
        (i < changes.size() && changes[i].vertex < later.changes[j].vertex)) {
      out.push_back(changes[i++]);
    } else if (i == changes.size() || later.changes[j].vertex < changes[i].vertex) {
      out.push_back(later.changes[j++]);
    } else {
      // The same vertex in both: the stroke goes from the earliest "before"
      // to the latest "after".
      VertexChange c = changes[i++];
      const VertexChange& l = later.changes[j++];
      c.frontAfter = l.frontAfter;
      c.backAfter = l.backAfter;
      c.offsetAfter = l.offsetAfter;
      c.curvedAfter = l.curvedAfter;
      out.push_back(c);
    }
  }
  for (std::size_t k = 1; k < out.size(); ++k)
    CHECK_MSG(out[k - 1].vertex < out[k].vertex, "change sets must be sorted by vertex");
  changes = std::move(out);
}

std::size_t ChangeSet::bytes() const {
  return sizeof(ChangeSet) + changes.capacity() * sizeof(VertexChange);
}

}  // namespace thinvol::interaction
