// The procedural scroll: readBox equals the voxel function evaluated directly
// (level 0 and coarse levels, boxes across chunk edges), air chunks are
// absent and the chunk bound never hides a non-zero voxel, coarse levels
// resemble the box means of the fine one, opening the 10¹²-voxel scroll
// allocates nothing in proportion to it, and a winding segment's shell
// touches a small fraction of the bricks.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>

#include "scene/ProceduralScroll.hpp"
#include "scene/Residency.hpp"
#include "scene/Shell.hpp"

namespace thinvol {
namespace {

// The process's resident set (kB), from /proc/self/status.
long residentKb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

std::vector<std::uint16_t> readBox(VolumeSource& s, int level, glm::ivec3 lo, glm::ivec3 hi) {
  const glm::ivec3 n = hi - lo;
  std::vector<std::uint16_t> v(std::size_t(n.x) * n.y * n.z);
  auto r = s.readBox(level, lo, hi,
                     std::span<std::byte>(reinterpret_cast<std::byte*>(v.data()), v.size() * 2));
  EXPECT_TRUE(r.ok()) << r.error().message();
  return v;
}

// The voxel index nearest to a physical point at a level.
glm::ivec3 indexOf(const SourceLevel& l, glm::dvec3 p) {
  return glm::ivec3(glm::round((p - l.origin) / l.spacing));
}

// Every voxel of the box against voxel(); returns how many are non-zero and
// how many carry ink (above the body's value plus the noise).
void expectBoxMatches(ProceduralScroll& s, int level, glm::ivec3 lo, glm::ivec3 hi, int& nonZero,
                      int& inked) {
  const std::vector<std::uint16_t> v = readBox(s, level, lo, hi);
  const glm::ivec3 n = hi - lo;
  int mismatches = 0;
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        const std::uint16_t got = v[(std::size_t(k) * n.y + j) * n.x + i];
        const std::uint16_t want = s.voxel(level, lo + glm::ivec3(i, j, k));
        if (got != want && ++mismatches <= 5)
          ADD_FAILURE() << "level " << level << " voxel " << lo.x + i << "," << lo.y + j << ","
                        << lo.z + k << ": " << got << " != " << want;
        if (got > 0) ++nonZero;
        if (got > s.params().bodyValue + s.params().noise + 1000.0) ++inked;
      }
  EXPECT_EQ(mismatches, 0);
}

TEST(ProceduralScroll, OpensTheHugeScrollInConstantMemory) {
  const long before = residentKb();
  auto t0 = std::chrono::steady_clock::now();
  auto s = makeProceduralScroll(ProceduralScrollParams::huge());
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_GE(before, 0);
  EXPECT_GE(s->level(0).voxelCount(), std::uint64_t(1'000'000'000'000));
  EXPECT_EQ(s->level(0).dims, glm::ivec3(10000));
  EXPECT_EQ(s->level(0).chunk, glm::ivec3(128));
  EXPECT_EQ(s->type(), VoxelType::U16);
  // 10000 -> 5000 -> ... -> 79: eight levels, each 2^l coarser.
  ASSERT_EQ(s->levelCount(), 8);
  EXPECT_EQ(s->level(7).dims, glm::ivec3(79));
  EXPECT_DOUBLE_EQ(s->level(3).spacing.x, 8.0 * 0.008);
  EXPECT_DOUBLE_EQ(s->level(1).origin.x, 0.5 * 0.008);
  // Reading a few chunks near the sheet keeps memory at a few chunks too.
  const glm::ivec3 c = indexOf(s->level(0), {40.0 + 21.0, 40.0, 40.0}) / 128;
  std::vector<glm::ivec3> chunks = {c, c + glm::ivec3(0, 1, 0), c + glm::ivec3(0, 0, 1)};
  auto data = s->readChunks(0, chunks);
  for (auto& d : data) {
    ASSERT_TRUE(d.ok());
    EXPECT_TRUE(d.value().has_value());
  }
  data.clear();
  const long after = residentKb();
  EXPECT_LT(after - before, 64 * 1024) << before << " kB -> " << after << " kB";
  EXPECT_LT(ms, 1000.0);
}

TEST(ProceduralScroll, ReadBoxEqualsTheVoxelFunction) {
  auto s = makeProceduralScroll(ProceduralScrollParams::huge());
  // Boxes across the sheet of winding 3 (r = 21 mm at φ = 0), one across a
  // chunk edge in x (7680) and one in z; then the same place on coarse levels.
  const glm::dvec3 onSheet(40.0 - 0.004 + 21.0, 39.996, 40.0);
  int nonZero = 0, inked = 0;
  const glm::ivec3 c0 = indexOf(s->level(0), onSheet);
  expectBoxMatches(*s, 0, c0 - glm::ivec3(30, 6, 2), c0 + glm::ivec3(40, 6, 2), nonZero, inked);
  expectBoxMatches(*s, 0, glm::ivec3(7640, 4990, 5118), glm::ivec3(7700, 4996, 5122), nonZero,
                   inked);
  for (int level : {2, 5, 7}) {
    const glm::ivec3 c = indexOf(s->level(level), onSheet);
    const glm::ivec3 lo = glm::max(c - 6, glm::ivec3(0));
    expectBoxMatches(*s, level, lo, glm::min(c + 6, s->level(level).dims), nonZero, inked);
  }
  EXPECT_GT(nonZero, 500);
  // Ink somewhere along a few millimetres of the outer face.
  const glm::ivec3 ink = indexOf(s->level(0), onSheet + glm::dvec3(0.1, 0.0, 0.0));
  expectBoxMatches(*s, 0, ink - glm::ivec3(1, 300, 60), ink + glm::ivec3(2, 300, 60), nonZero,
                   inked);
  EXPECT_GT(inked, 1000);
}

TEST(ProceduralScroll, AirChunksAreAbsentAndTheBoundIsConservative) {
  auto s = makeProceduralScroll(ProceduralScrollParams::huge());
  // The corner, the axis (inside the innermost winding), between windings
  // 2 and 3 (r = 18.5 mm) and above the sheet: provably air.
  const std::vector<glm::ivec3> air = {glm::ivec3(0), glm::ivec3(39, 39, 39),
                                       glm::ivec3(7312 / 128, 39, 39), glm::ivec3(60, 39, 77)};
  auto t0 = std::chrono::steady_clock::now();
  auto r = s->readChunks(0, air);
  for (std::size_t i = 0; i < air.size(); ++i) {
    EXPECT_EQ(s->presence(0, air[i]), ChunkPresence::Absent) << i;
    ASSERT_TRUE(r[i].ok());
    EXPECT_FALSE(r[i].value().has_value()) << i;
  }
  // A whole row of the level's chunks through the roll: mostly air, cheap.
  std::vector<glm::ivec3> row;
  for (int x = 0; x < 79; ++x) row.emplace_back(x, 39, 39);
  int absent = 0;
  for (glm::ivec3 c : row) absent += s->presence(0, c) == ChunkPresence::Absent;
  EXPECT_GT(absent, 79 / 2);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);

  // Small instance, 16³ chunks: every voxel of every chunk the bound calls
  // air is zero by the voxel function itself (levels 0 and 1).
  ProceduralScrollParams p = ProceduralScrollParams::scaledTo(160);
  p.chunk = 16;
  auto small = makeProceduralScroll(p);
  int checked = 0;
  ASSERT_EQ(small->levelCount(), 2);
  for (int level = 0; level < 2; ++level) {
    const SourceLevel& l = small->level(level);
    const glm::ivec3 n = l.chunkCount();
    for (int cz = 0; cz < n.z; ++cz)
      for (int cy = 0; cy < n.y; ++cy)
        for (int cx = 0; cx < n.x; ++cx) {
          const glm::ivec3 c(cx, cy, cz);
          if (small->chunkMayHoldSheet(level, c)) continue;
          ++checked;
          const glm::ivec3 lo = c * l.chunk, hi = glm::min(lo + l.chunk, l.dims);
          for (int k = lo.z; k < hi.z; ++k)
            for (int j = lo.y; j < hi.y; ++j)
              for (int i = lo.x; i < hi.x; ++i)
                if (small->voxel(level, {i, j, k}) != 0) {
                  FAIL() << "level " << level << " chunk " << cx << "," << cy << "," << cz
                         << " called air holds voxel " << i << "," << j << "," << k;
                }
        }
  }
  EXPECT_GT(checked, 100);
}

TEST(ProceduralScroll, CoarseLevelsResembleTheBoxMeansOfTheFineLevel) {
  // A 128³ region of level 0 across the sheet of winding 3 and its ink,
  // made into 2^l-voxel block means, against the same region of level l
  // (its voxel i covers fine voxels [2^l i, 2^l (i + 1))).
  auto s = makeProceduralScroll(ProceduralScrollParams::huge());
  const glm::ivec3 lo0 = glm::ivec3(7560, 4936, 4936);
  const int side = 128;
  const std::vector<std::uint16_t> fine = readBox(*s, 0, lo0, lo0 + side);
  for (int level = 1; level <= 3; ++level) {
    const int f = 1 << level, n = side / f;
    std::vector<double> mean(std::size_t(n) * n * n, 0.0);
    for (int k = 0; k < side; ++k)
      for (int j = 0; j < side; ++j)
        for (int i = 0; i < side; ++i)
          mean[(std::size_t(k / f) * n + j / f) * n + i / f] +=
              fine[(std::size_t(k) * side + j) * side + i] / double(f * f * f);
    const std::vector<std::uint16_t> v = readBox(*s, level, lo0 / f, lo0 / f + n);
    double ma = 0.0, mb = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      ma += mean[i];
      mb += v[i];
    }
    ma /= double(v.size());
    mb /= double(v.size());
    double sab = 0.0, saa = 0.0, sbb = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      sab += (mean[i] - ma) * (v[i] - mb);
      saa += (mean[i] - ma) * (mean[i] - ma);
      sbb += (v[i] - mb) * (v[i] - mb);
    }
    const double corr = sab / std::sqrt(saa * sbb);
    EXPECT_GT(ma, 500.0) << "the region holds the sheet";
    EXPECT_NEAR(mb / ma, 1.0, 0.03) << "level " << level << ": mean " << mb << " vs " << ma;
    EXPECT_GT(corr, 0.95) << "level " << level;
  }
}

TEST(ProceduralScroll, TheCoarsestLevelKeepsTheMeanOfTheLevelAbove) {
  // Level l of the 10000³ scroll is the same function sampled 2^l coarser:
  // the coarsest level's mean is close to the mean of level 6 made into
  // 2x2x2 means.
  auto s = makeProceduralScroll(ProceduralScrollParams::huge());
  const SourceLevel& l6 = s->level(6);
  const SourceLevel& l7 = s->level(7);
  const std::vector<std::uint16_t> a = readBox(*s, 6, glm::ivec3(0), l6.dims);
  const std::vector<std::uint16_t> b = readBox(*s, 7, glm::ivec3(0), l7.dims);
  double ma = 0.0, mb = 0.0;
  for (auto v : a) ma += v;
  for (auto v : b) mb += v;
  ma /= double(a.size());
  mb /= double(b.size());
  // Level 6 has 157³ voxels, level 7 79³ covering 158³: the same volume
  // within half a coarse voxel per axis.
  EXPECT_NEAR(mb / ma, 1.0, 0.05) << mb << " vs " << ma;
  EXPECT_GT(ma, 10.0);
}

TEST(ProceduralScroll, ASegmentShellTouchesFewBricks) {
  auto s = makeProceduralScroll(ProceduralScrollParams::huge());
  ScrollSegment seg;
  seg.arcLength = 4.0;
  seg.height = 2.0;
  seg.verticesU = 200;
  seg.verticesV = 50;
  MeshPair mesh = s->segmentMesh(seg);
  EXPECT_EQ(mesh.curved.size(), 200u * 50u);
  EXPECT_EQ(mesh.faces.size(), 2u * 199u * 49u);
  std::vector<std::string> warnings;
  auto valid = validateMeshPair(mesh, "curved", "flat", &warnings);
  ASSERT_TRUE(valid.ok()) << valid.error().message();
  EXPECT_TRUE(warnings.empty());
  // M_flat is isometric along u: its width is the arc length.
  glm::dvec3 lo, hi;
  boundingBox(mesh.flat, lo, hi);
  EXPECT_NEAR(hi.x - lo.x, 4.0, 1e-9);
  EXPECT_NEAR(hi.y - lo.y, 2.0, 1e-9);

  // M_curv lies on the sheet: the voxel under every 97th vertex is body.
  const SourceLevel& l0 = s->level(0);
  for (std::size_t i = 0; i < mesh.curved.size(); i += 97) {
    const glm::ivec3 v = indexOf(l0, mesh.curved[i]);
    EXPECT_GE(s->voxel(0, v), std::uint16_t(0.5 * s->params().bodyValue)) << i;
  }

  const double reach = 32.0 * l0.spacing.x;  // ±32 voxels
  Shell shell = Shell::build(mesh, reach, reach);
  ResidencyParams rp;
  const BrickSet set0 = shellBricks(shell, rp, l0, 128);
  const ResidencyStats st0 = set0.stats(2);
  EXPECT_GT(st0.bricks, 10u);
  EXPECT_LT(st0.fraction, 1e-4);
  // Every vertex's brick, and the chunk bound agrees those chunks hold sheet.
  for (std::size_t i = 0; i < mesh.curved.size(); i += 53) {
    const glm::ivec3 b = indexOf(l0, mesh.curved[i]) / 128;
    EXPECT_TRUE(set0.contains(b)) << i;
    EXPECT_TRUE(s->chunkMayHoldSheet(0, b)) << i;
  }
  const int top = s->levelCount() - 1;
  const BrickSet setTop = shellBricks(shell, rp, s->level(top), 128);
  EXPECT_GE(setTop.size(), 1u);
  EXPECT_LE(setTop.size(), 1u);  // the coarsest level is one chunk
}

}  // namespace
}  // namespace thinvol
