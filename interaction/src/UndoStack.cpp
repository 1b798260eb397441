// Undo / redo at stroke granularity (spec §4). A stroke holds only the
// touched vertices' before/after values; normals and frames are recomputed
// from the restored positions (applyChangeSet), which reproduces them bit for
// bit because they are pure functions of the positions.
#include "interaction/UndoStack.hpp"

#include "interaction/Tools.hpp"

namespace thinvol::interaction {

void UndoStack::push(ChangeSet stroke) {
  // A new edit forks history: what was undone cannot be redone any more.
  for (const ChangeSet& cs : redo_) bytes_ -= cs.bytes();
  redo_.clear();
  if (stroke.empty()) return;
  stroke.changes.shrink_to_fit();  // count what is held, not what was reserved
  bytes_ += stroke.bytes();
  undo_.push_back(std::move(stroke));
  trim();
}

void UndoStack::trim() {
  // The bound is hard: a single stroke larger than maxBytes is not kept
  // either (its edit stays applied, it just cannot be undone).
  while (bytes_ > maxBytes_ && !undo_.empty()) {
    bytes_ -= undo_.front().bytes();
    undo_.pop_front();
    ++dropped_;
  }
}

bool UndoStack::undo(Shell& shell) {
  if (undo_.empty()) return false;
  applyChangeSet(shell, undo_.back(), false);
  redo_.push_back(std::move(undo_.back()));
  undo_.pop_back();
  return true;
}

bool UndoStack::redo(Shell& shell) {
  if (redo_.empty()) return false;
  applyChangeSet(shell, redo_.back(), true);
  undo_.push_back(std::move(redo_.back()));
  redo_.pop_back();
  return true;
}

void UndoStack::clear() {
  undo_.clear();
  redo_.clear();
  bytes_ = 0;
}

void UndoStack::setMaxBytes(std::size_t maxBytes) {
  maxBytes_ = maxBytes;
  trim();
}

}  // namespace thinvol::interaction
