// Shared fixtures for the interaction tests: shells on analytic grids and an
// exact (bitwise) comparison of everything a Shell holds per vertex.
#pragma once

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "TestMeshes.hpp"
#include "scene/Shell.hpp"

namespace thinvol::test {

// A bumpy sheet over [0, lu] x [0, lv]: curved in both directions so that
// every normal and frame differs from its neighbours'.
inline Shell bumpyShell(int nu, int nv, double lu = 3.0, double lv = 2.0, double front = 1.0,
                        double back = 1.0) {
  auto map = [](double u, double v) {
    return glm::dvec3(u, v, 0.3 * std::sin(2.0 * u) * std::cos(1.5 * v) + 0.1 * u * v);
  };
  return Shell::build(gridPair(nu, nv, lu, lv, map, Diagonal::Alternating), front, back);
}

inline bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}
inline bool sameBits(const glm::dvec3& a, const glm::dvec3& b) {
  return sameBits(a.x, b.x) && sameBits(a.y, b.y) && sameBits(a.z, b.z);
}

// Every per-vertex value and the fallback counts, bit for bit; reports the
// first difference only (a mismatch usually spreads).
inline ::testing::AssertionResult shellsIdentical(const Shell& a, const Shell& b) {
  if (a.vertexCount() != b.vertexCount()) return ::testing::AssertionFailure() << "vertex count";
  for (std::size_t v = 0; v < a.vertexCount(); ++v) {
    if (!sameBits(a.mesh.curved[v], b.mesh.curved[v]))
      return ::testing::AssertionFailure() << "curved position of vertex " << v;
    if (!sameBits(a.normals[v], b.normals[v]))
      return ::testing::AssertionFailure() << "normal of vertex " << v;
    const Frame &fa = a.frames[v], &fb = b.frames[v];
    if (!sameBits(fa.x, fb.x) || !sameBits(fa.y, fb.y) || !sameBits(fa.n, fb.n))
      return ::testing::AssertionFailure() << "frame of vertex " << v;
    if (!sameBits(a.front[v], b.front[v]) || !sameBits(a.back[v], b.back[v]))
      return ::testing::AssertionFailure() << "front/back of vertex " << v;
  }
  for (int k = 0; k < kFallbackCount; ++k)
    if (a.fallbacks.n[std::size_t(k)] != b.fallbacks.n[std::size_t(k)])
      return ::testing::AssertionFailure()
             << "fallback count " << toString(Fallback(k)) << ": " << a.fallbacks.n[std::size_t(k)]
             << " vs " << b.fallbacks.n[std::size_t(k)];
  return ::testing::AssertionSuccess();
}

// The same shell with normals, frames and counts from a full recompute.
inline Shell fullyRecomputed(const Shell& s) {
  Shell r = s;
  r.recomputeFrames();
  return r;
}

}  // namespace thinvol::test
