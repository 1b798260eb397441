// The tools of spec §4: ray-length laws with clamping and pressure, the
// smooth law, vertex moves, and incremental frames equal to a full
// recompute bit for bit (fallback counts included).
#include "interaction/Tools.hpp"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "InteractionTestUtil.hpp"
#include "scene/Check.hpp"

namespace thinvol::interaction {
namespace {

using test::bumpyShell;
using test::fullyRecomputed;
using test::shellsIdentical;

std::vector<VertexWeight> someWeights(const Shell& s, unsigned seed, double fraction = 0.3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<VertexWeight> w;
  for (std::uint32_t v = 0; v < s.vertexCount(); ++v)
    if (u(rng) < fraction) w.push_back({v, 0.05 + 0.95 * u(rng)});
  return w;
}

TEST(Tools, NamesRoundTrip) {
  for (Tool t : {Tool::Front, Tool::Back, Tool::Both, Tool::Vertex, Tool::Smooth, Tool::Offset})
    EXPECT_EQ(parseTool(toString(t)), t);
  EXPECT_FALSE(parseTool("Front").has_value());
  EXPECT_FALSE(parseTool("").has_value());
}

// The offset tool paints the signed slab offset (either sign, no clamp),
// undo restores it; a layer step (mapOffsets) moves every vertex's offset
// by one step, keeping what was painted, and is undone in one go.
TEST(Tools, OffsetToolAndLayerStepsAreSignedAndUndoable) {
  Shell s = bumpyShell(8, 6, 3.0, 2.0, 0.2, 0.3);
  const Shell before = s;
  auto w = someWeights(s, 9);
  ToolSettings set;
  set.tool = Tool::Offset;
  set.sign = -1;
  set.strength = 2.0;
  ChangeSet cs = applyTool(s, w, set, 0.5, 1.0);
  ASSERT_EQ(cs.changes.size(), w.size());
  for (const VertexWeight& vw : w) {
    EXPECT_EQ(s.offset[vw.vertex], -2.0 * vw.weight * 0.5) << "negative offsets are allowed";
    EXPECT_EQ(s.front[vw.vertex], before.front[vw.vertex]);
    EXPECT_EQ(s.back[vw.vertex], before.back[vw.vertex]);
  }
  const Shell painted = s;
  ChangeSet step = mapOffsets(s, [](double o) { return o + 0.25; });
  EXPECT_EQ(step.changes.size(), s.vertexCount());
  for (std::uint32_t v = 0; v < s.vertexCount(); ++v)
    EXPECT_EQ(s.offset[v], painted.offset[v] + 0.25) << v;
  applyChangeSet(s, step, false);
  EXPECT_EQ(s.offset, painted.offset);
  applyChangeSet(s, cs, false);
  EXPECT_EQ(s.offset, before.offset);
  // A length stroke's changes keep the offset (they carry it unchanged).
  ChangeSet again = applyTool(s, w, set, 0.5, 1.0);
  set.tool = Tool::Both;
  set.sign = +1;
  ChangeSet lengths = applyTool(s, w, set, 0.5, 1.0);
  applyChangeSet(s, lengths, false);
  for (const VertexWeight& vw : w) EXPECT_NE(s.offset[vw.vertex], 0.0);
  applyChangeSet(s, again, false);
  EXPECT_EQ(s.offset, before.offset);
}

TEST(Tools, RayLengthLawWithPressureAndClamping) {
  for (Tool tool : {Tool::Front, Tool::Back, Tool::Both})
    for (int sign : {+1, -1})
      for (double pressure : {1.0, 0.25, 3.0 /* clamped to 1 */, -1.0 /* clamped to 0 */}) {
        Shell s = bumpyShell(8, 6, 3.0, 2.0, 0.2, 0.3);
        const Shell before = s;
        auto w = someWeights(s, 5);
        ToolSettings set;
        set.tool = tool;
        set.sign = sign;
        set.strength = 2.0;
        const double dt = 0.1;
        ChangeSet cs = applyTool(s, w, set, dt, pressure);
        EXPECT_FALSE(cs.movedVertices);
        const double p = std::clamp(pressure, 0.0, 1.0);
        std::vector<bool> touched(s.vertexCount(), false);
        for (const VertexWeight& vw : w) {
          std::uint32_t v = vw.vertex;
          touched[v] = true;
          double delta = sign * 2.0 * p * vw.weight * dt;
          double f = tool == Tool::Back ? before.front[v] : std::max(0.0, before.front[v] + delta);
          double b = tool == Tool::Front ? before.back[v] : std::max(0.0, before.back[v] + delta);
          EXPECT_EQ(s.front[v], f);
          EXPECT_EQ(s.back[v], b);
        }
        for (std::uint32_t v = 0; v < s.vertexCount(); ++v)
          if (!touched[v]) {
            EXPECT_EQ(s.front[v], before.front[v]);
            EXPECT_EQ(s.back[v], before.back[v]);
          }
        // The change set lists exactly the vertices that changed, sorted.
        std::size_t changedCount = 0;
        for (std::uint32_t v = 0; v < s.vertexCount(); ++v)
          changedCount += s.front[v] != before.front[v] || s.back[v] != before.back[v];
        ASSERT_EQ(cs.changes.size(), changedCount);
        for (std::size_t k = 0; k < cs.changes.size(); ++k) {
          const VertexChange& c = cs.changes[k];
          if (k) {
            EXPECT_LT(cs.changes[k - 1].vertex, c.vertex);
          }
          EXPECT_EQ(c.frontBefore, before.front[c.vertex]);
          EXPECT_EQ(c.frontAfter, s.front[c.vertex]);
          EXPECT_EQ(c.backBefore, before.back[c.vertex]);
          EXPECT_EQ(c.backAfter, s.back[c.vertex]);
          EXPECT_EQ(c.curvedBefore, c.curvedAfter);
        }
        if (p == 0.0) {
          EXPECT_TRUE(cs.empty());
        }
        EXPECT_TRUE(shellsIdentical(fullyRecomputed(s), s));  // frames untouched
      }
}

TEST(Tools, ClampsAtZeroAndRecordsNothingBelow) {
  Shell s = bumpyShell(4, 4, 1.0, 1.0, 0.05, 0.05);
  std::vector<VertexWeight> w{{3, 1.0}, {7, 0.5}};
  ToolSettings set;
  set.sign = -1;
  set.strength = 10.0;
  ChangeSet cs = applyTool(s, w, set, 1.0);
  EXPECT_EQ(cs.changes.size(), 2u);
  EXPECT_EQ(s.front[3], 0.0);
  EXPECT_EQ(s.back[7], 0.0);
  // Already at 0: pushing further changes nothing and records nothing.
  EXPECT_TRUE(applyTool(s, w, set, 1.0).empty());
}

TEST(Tools, SmoothRelaxesTowardsTheRingMean) {
  Shell s = bumpyShell(6, 6);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 2.0);
  for (auto& f : s.front) f = u(rng);
  for (auto& b : s.back) b = u(rng);
  const Shell before = s;
  auto w = someWeights(s, 9, 0.5);
  ToolSettings set;
  set.tool = Tool::Smooth;
  set.sign = -1;  // ignored
  set.strength = 3.0;
  const double dt = 0.2, pressure = 0.5;
  applyTool(s, w, set, dt, pressure);
  for (const VertexWeight& vw : w) {
    std::uint32_t v = vw.vertex;
    double mf = 0, mb = 0;
    for (auto it = s.adjacency.ringBegin(v); it != s.adjacency.ringEnd(v); ++it) {
      mf += before.front[*it];  // means of the values before, not the partly smoothed ones
      mb += before.back[*it];
    }
    mf /= double(s.adjacency.ringSize(v));
    mb /= double(s.adjacency.ringSize(v));
    double lambda = std::min(1.0, 3.0 * pressure * vw.weight * dt);
    EXPECT_NEAR(s.front[v], before.front[v] + lambda * (mf - before.front[v]), 1e-15);
    EXPECT_NEAR(s.back[v], before.back[v] + lambda * (mb - before.back[v]), 1e-15);
  }
  // A rate over 1 stops at the mean instead of overshooting.
  Shell t = before;
  set.strength = 1e6;
  applyTool(t, {{20, 1.0}}, set, 1.0);
  double mean = 0;
  for (auto it = t.adjacency.ringBegin(20); it != t.adjacency.ringEnd(20); ++it)
    mean += before.front[*it];
  EXPECT_NEAR(t.front[20], mean / double(t.adjacency.ringSize(20)), 1e-14);
}

TEST(Tools, VertexMoveAlongNormalKeepsFramesExact) {
  Shell s = bumpyShell(12, 10);
  const Shell before = s;
  auto w = someWeights(s, 4, 0.2);
  ToolSettings set;
  set.tool = Tool::Vertex;
  set.sign = -1;
  set.strength = 0.5;
  ChangeSet cs = applyTool(s, w, set, 0.1, 0.8);
  EXPECT_TRUE(cs.movedVertices);
  ASSERT_EQ(cs.changes.size(), w.size());
  for (std::size_t k = 0; k < w.size(); ++k) {
    std::uint32_t v = w[k].vertex;
    glm::dvec3 want =
        before.mesh.curved[v] + (-1 * 0.5 * 0.8 * w[k].weight * 0.1) * before.normals[v];
    EXPECT_EQ(s.mesh.curved[v], want);
    EXPECT_EQ(cs.changes[k].curvedBefore, before.mesh.curved[v]);
    EXPECT_EQ(cs.changes[k].curvedAfter, want);
    EXPECT_EQ(cs.changes[k].frontAfter, cs.changes[k].frontBefore);
  }
  EXPECT_TRUE(shellsIdentical(fullyRecomputed(s), s));
}

TEST(Tools, IncrementalFramesEqualFullRecomputeAfterRandomMoves) {
  Shell s = bumpyShell(20, 16);
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<std::uint32_t> pick(0, std::uint32_t(s.vertexCount() - 1));
  for (int round = 0; round < 40; ++round) {
    // A clustered set (one brush dab) plus a few scattered ones, moved in
    // arbitrary directions (not only along normals).
    std::vector<std::uint32_t> moved;
    std::uint32_t centre = pick(rng);
    moved.push_back(centre);
    for (auto it = s.adjacency.ringBegin(centre); it != s.adjacency.ringEnd(centre); ++it)
      moved.push_back(*it);
    for (int k = 0; k < 3; ++k) moved.push_back(pick(rng));
    std::sort(moved.begin(), moved.end());
    moved.erase(std::unique(moved.begin(), moved.end()), moved.end());
    std::vector<glm::dvec3> previous;
    for (std::uint32_t v : moved) {
      previous.push_back(s.mesh.curved[v]);
      s.mesh.curved[v] += 0.05 * glm::dvec3(u(rng), u(rng), u(rng));
    }
    updateFramesAround(s, moved, previous);
    ASSERT_TRUE(shellsIdentical(fullyRecomputed(s), s)) << "round " << round;
  }
}

TEST(Tools, FallbackCountsStayExactThroughDegenerateMoves) {
  // Collapsing the grid's corner vertex onto its diagonal neighbour makes
  // both corner faces zero-area and the corner's normal isolated (spec §2
  // fallbacks); moving it back removes them again.
  Shell s = Shell::build(
      test::gridPair(5, 5, 1.0, 1.0, [](double u, double v) { return glm::dvec3(u, v, u * v); }), 1,
      1);
  ASSERT_EQ(s.fallbacks.total(), 0u);
  const std::uint32_t corner = 0, diagonal = 7;  // (0,0) and (1,1): faces {0,1,7}, {0,7,6}
  std::vector<glm::dvec3> previous{s.mesh.curved[corner]};
  s.mesh.curved[corner] = s.mesh.curved[diagonal];
  updateFramesAround(s, {corner}, previous);
  Shell full = fullyRecomputed(s);
  EXPECT_GT(full.fallbacks[Fallback::ZeroAreaFace], 0u);
  EXPECT_GT(full.fallbacks[Fallback::IsolatedNormal], 0u);
  EXPECT_TRUE(shellsIdentical(full, s));

  // The collapsed corner borrows its normal from its neighbours' faces, so a
  // move two rings away (vertex 2 is a neighbour of the corner's neighbour 1)
  // changes it: the reason frameRegion is the 2-ring, not the 1-ring.
  const glm::dvec3 farBefore = s.mesh.curved[2];
  const glm::dvec3 cornerNormal = s.normals[corner];
  s.mesh.curved[2] += glm::dvec3(0.0, 0.1, 0.3);
  updateFramesAround(s, {2}, {farBefore});
  EXPECT_NE(s.normals[corner], cornerNormal);
  EXPECT_TRUE(shellsIdentical(fullyRecomputed(s), s));
  s.mesh.curved[2] = farBefore;
  updateFramesAround(s, {2}, {farBefore + glm::dvec3(0.0, 0.1, 0.3)});
  EXPECT_TRUE(shellsIdentical(full, s));

  previous = {s.mesh.curved[corner]};
  s.mesh.curved[corner] = glm::dvec3(0, 0, 0);
  updateFramesAround(s, {corner}, previous);
  EXPECT_EQ(s.fallbacks.total(), 0u);
  EXPECT_TRUE(shellsIdentical(fullyRecomputed(s), s));

  // Without the previous positions the counts are left alone, the geometry
  // is still exact.
  s.mesh.curved[corner] = s.mesh.curved[diagonal];
  updateFramesAround(s, {corner});
  EXPECT_EQ(s.fallbacks.total(), 0u);
  Shell r = fullyRecomputed(s);
  r.fallbacks = s.fallbacks;
  EXPECT_TRUE(shellsIdentical(r, s));
}

TEST(Tools, FrameRegionIsTheTwoRing) {
  Shell s = bumpyShell(10, 10);
  const std::uint32_t v = 5 * 11 + 5;  // an interior vertex
  auto region = frameRegion(s, {v, v});
  EXPECT_TRUE(std::is_sorted(region.begin(), region.end()));
  EXPECT_TRUE(std::binary_search(region.begin(), region.end(), v));
  for (auto it = s.adjacency.ringBegin(v); it != s.adjacency.ringEnd(v); ++it)
    for (auto jt = s.adjacency.ringBegin(*it); jt != s.adjacency.ringEnd(*it); ++jt)
      EXPECT_TRUE(std::binary_search(region.begin(), region.end(), *jt));
  EXPECT_LT(region.size(), 30u);
}

TEST(Tools, ProgrammingErrorsAreCaught) {
  Shell s = bumpyShell(3, 3);
  ToolSettings set;
  set.sign = 0;
  EXPECT_THROW(applyTool(s, {{0, 1.0}}, set, 0.1), InternalError);
  set.sign = 1;
  EXPECT_THROW(applyTool(s, {{0, 1.0}, {0, 0.5}}, set, 0.1), InternalError);  // listed twice
  EXPECT_THROW(applyTool(s, {{1000, 1.0}}, set, 0.1), InternalError);         // out of range
  EXPECT_THROW(applyTool(s, {{0, 1.0}}, set, -0.1), InternalError);           // negative dt
  // Unsorted input is fine; the change set comes out sorted.
  ChangeSet cs = applyTool(s, {{5, 1.0}, {2, 1.0}}, set, 0.1);
  ASSERT_EQ(cs.changes.size(), 2u);
  EXPECT_EQ(cs.changes[0].vertex, 2u);
}

}  // namespace
}  // namespace thinvol::interaction
