// Undo / redo at stroke granularity (spec §4): bit-identical round trips,
// merged strokes, and the memory bound dropping the oldest strokes.
#include "interaction/UndoStack.hpp"

#include <random>

#include <gtest/gtest.h>

#include "InteractionTestUtil.hpp"
#include "interaction/Brush.hpp"
#include "interaction/Tools.hpp"

namespace thinvol::interaction {
namespace {

using test::bumpyShell;
using test::shellsIdentical;

// One stroke: several brush applications along a short drag, merged.
ChangeSet stroke(Shell& s, const BrushIndex& index, Tool tool, int sign, double x, double y) {
  ToolSettings set;
  set.tool = tool;
  set.sign = sign;
  set.strength = tool == Tool::Vertex ? 0.2 : 2.0;
  set.shape.angleDegrees = 15.0;
  ChangeSet cs;
  for (int step = 0; step < 5; ++step) {
    PointerRay ray{{x + 0.05 * step, y, 1.0}, {0.1, 0.05, -1.0}};
    cs.merge(applyTool(s, index.evaluate(ray, set.shape), set, 1.0 / 30.0, 0.9));
  }
  return cs;
}

TEST(ChangeSet, MergeKeepsFirstBeforeAndLastAfter) {
  auto change = [](std::uint32_t v, double f0, double f1) {
    VertexChange c;
    c.vertex = v;
    c.frontBefore = f0;
    c.frontAfter = f1;
    return c;
  };
  ChangeSet a, b;
  a.changes = {change(1, 0, 1), change(4, 0, 2)};
  b.changes = {change(0, 5, 6), change(4, 2, 3), change(9, 1, 0)};
  b.movedVertices = true;
  a.merge(b);
  ASSERT_EQ(a.changes.size(), 4u);
  EXPECT_EQ(a.changes[0].vertex, 0u);
  EXPECT_EQ(a.changes[2].vertex, 4u);
  EXPECT_EQ(a.changes[2].frontBefore, 0.0);
  EXPECT_EQ(a.changes[2].frontAfter, 3.0);
  EXPECT_EQ(a.changes[3].vertex, 9u);
  EXPECT_TRUE(a.movedVertices);
  EXPECT_EQ(a.firstVertex(), 0u);
  EXPECT_EQ(a.lastVertex(), 9u);
  EXPECT_EQ(a.bytes(), sizeof(ChangeSet) + a.changes.capacity() * sizeof(VertexChange));
}

TEST(UndoStack, RoundTripIsBitIdentical) {
  Shell s = bumpyShell(30, 20);
  BrushIndex index(s.mesh.flat);
  UndoStack undo;
  std::vector<Shell> states{s};
  const Tool tools[] = {Tool::Both,   Tool::Vertex, Tool::Front,
                        Tool::Smooth, Tool::Vertex, Tool::Back};
  for (int k = 0; k < 6; ++k) {
    ChangeSet cs = stroke(s, index, tools[k], k % 2 ? -1 : 1, 0.4 + 0.35 * k, 0.6 + 0.15 * k);
    ASSERT_FALSE(cs.empty());
    undo.push(std::move(cs));
    states.push_back(s);
  }
  EXPECT_EQ(undo.undoCount(), 6u);
  for (int k = 5; k >= 0; --k) {
    ASSERT_TRUE(undo.undo(s));
    ASSERT_TRUE(shellsIdentical(states[std::size_t(k)], s)) << "after undoing stroke " << k;
  }
  EXPECT_FALSE(undo.undo(s));
  for (int k = 1; k <= 6; ++k) {
    ASSERT_TRUE(undo.redo(s));
    ASSERT_TRUE(shellsIdentical(states[std::size_t(k)], s)) << "after redoing stroke " << k;
  }
  EXPECT_FALSE(undo.redo(s));
  // Half way back, then a new edit: the redo history is gone.
  undo.undo(s);
  undo.undo(s);
  EXPECT_EQ(undo.redoCount(), 2u);
  undo.push(stroke(s, index, Tool::Both, 1, 1.0, 1.0));
  EXPECT_FALSE(undo.canRedo());
  EXPECT_EQ(undo.undoCount(), 5u);
}

TEST(UndoStack, MemoryBoundDropsTheOldest) {
  Shell s = bumpyShell(30, 20);
  BrushIndex index(s.mesh.flat);
  std::vector<ChangeSet> strokes;
  std::vector<Shell> states{s};
  for (int k = 0; k < 5; ++k) {
    strokes.push_back(stroke(s, index, Tool::Both, 1, 0.5 + 0.4 * k, 1.0));
    states.push_back(s);
  }
  // Room for the last three strokes only.
  std::size_t room = 0;
  for (int k = 2; k < 5; ++k) {
    ChangeSet c = strokes[std::size_t(k)];
    c.changes.shrink_to_fit();
    room += c.bytes();
  }
  UndoStack undo(room);
  for (const ChangeSet& cs : strokes) {
    undo.push(cs);
    EXPECT_LE(undo.bytes(), room);
  }
  EXPECT_EQ(undo.undoCount(), 3u);
  EXPECT_EQ(undo.droppedCount(), 2u);
  EXPECT_EQ(undo.bytes(), room);
  while (undo.undo(s)) {
  }
  // Strokes 0 and 1 can no longer be undone: the state is after stroke 1.
  EXPECT_TRUE(shellsIdentical(states[2], s));

  // A single stroke over the bound is not kept (the bound is hard).
  UndoStack tiny(sizeof(ChangeSet));
  tiny.push(strokes[0]);
  EXPECT_EQ(tiny.undoCount(), 0u);
  EXPECT_EQ(tiny.bytes(), 0u);
  // Shrinking the bound later drops as well; an empty stroke is not kept.
  UndoStack later;
  for (const ChangeSet& cs : strokes) later.push(cs);
  later.push(ChangeSet{});
  EXPECT_EQ(later.undoCount(), 5u);
  later.setMaxBytes(room);
  EXPECT_EQ(later.undoCount(), 3u);
  later.clear();
  EXPECT_EQ(later.bytes(), 0u);
  EXPECT_FALSE(later.canUndo());
}

}  // namespace
}  // namespace thinvol::interaction
