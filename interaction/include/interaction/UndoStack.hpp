// Undo / redo at stroke granularity; stores only the touched vertices'
// before/after values; memory-bounded (the oldest strokes are dropped).
//
// Memory is counted as ChangeSet::bytes() per stored stroke (the struct plus
// sizeof(VertexChange) per touched vertex), over both stacks. When a push
// takes the total over maxBytes, the oldest undo strokes are dropped until it
// fits; the bound is hard, so a single stroke larger than maxBytes is not
// kept (its edit stays applied but cannot be undone).
#pragma once

#include <cstddef>
#include <deque>

#include "interaction/ChangeSet.hpp"
#include "scene/Shell.hpp"

namespace thinvol::interaction {

class UndoStack {
 public:
  explicit UndoStack(std::size_t maxBytes = 256u << 20) : maxBytes_(maxBytes) {}

  void push(ChangeSet stroke);  // clears the redo stack; an empty stroke is not kept
  bool canUndo() const { return !undo_.empty(); }
  bool canRedo() const { return !redo_.empty(); }
  bool undo(Shell& shell);  // false if nothing to undo
  bool redo(Shell& shell);
  std::size_t bytes() const { return bytes_; }
  std::size_t undoCount() const { return undo_.size(); }
  std::size_t redoCount() const { return redo_.size(); }
  std::size_t maxBytes() const { return maxBytes_; }
  // Strokes dropped so far to respect the bound (for a status line / log).
  std::size_t droppedCount() const { return dropped_; }
  void setMaxBytes(std::size_t maxBytes);  // drops the oldest strokes if needed
  void clear();                            // forgets all history (a loaded session)

 private:
  void trim();

  std::size_t maxBytes_, bytes_ = 0, dropped_ = 0;
  std::deque<ChangeSet> undo_, redo_;
};

}  // namespace thinvol::interaction
