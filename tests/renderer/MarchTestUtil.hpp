// Helpers of the marching-feature tests (skipping, bricking, pre-integration,
// constant thickness): phantom settings, the cameras, image differences.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "TestPhantoms.hpp"
#include "scene/Camera.hpp"
#include "scene/Image.hpp"
#include "scene/Phantoms.hpp"
#include "scene/RenderParams.hpp"
#include "scene/Shell.hpp"

namespace thinvol::test {

inline const RenderMode kAllModes[] = {RenderMode::Dvr, RenderMode::Iso, RenderMode::IsoDistance,
                                       RenderMode::Mip};
inline const char* const kAllPhantoms[] = {"scroll", "papyrus", "dome", "battery"};

inline RenderParams phantomParams(const Phantom& ph, RenderMode m) {
  RenderParams p;
  p.mode = m;
  p.tfMin = ph.meta.tfMin;
  p.tfMax = ph.meta.tfMax;
  p.iso = ph.meta.iso;
  return p;
}

inline Shell phantomShell(const Phantom& ph) {
  return Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
}

inline Camera fitCamera(const Shell& shell, int width) {
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  return Camera::fit(lo, hi, width, Camera::fitHeight(lo, hi, width));
}

// A perspective view of (the middle of) M_flat from off its axis: the view
// rays meet the sheet at up to ~50° from its normal.
inline Camera obliqueCamera(const Shell& shell, int width, int height) {
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  Camera cam;
  cam.kind = Camera::Kind::Perspective;
  cam.width = width;
  cam.height = height;
  const glm::dvec3 c = 0.5 * (lo + hi);
  const double extent =
      std::min(1.3 * std::min(hi.x - lo.x, hi.y - lo.y), std::max(hi.x - lo.x, hi.y - lo.y));
  cam.target = c;
  cam.eye = c + glm::dvec3(0.35 * extent, -0.45 * extent, 0.9 * extent);
  cam.up = {0, 1, 0};
  cam.fovYDegrees = 50.0;
  return cam;
}

// The largest difference in any channel of any pixel (not 8-bit units).
inline double maxChannelDiff(const ImageRGBA& a, const ImageRGBA& b) {
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  double m = 0.0;
  for (std::size_t i = 0; i < std::min(a.pixels.size(), b.pixels.size()); ++i)
    for (int c = 0; c < 4; ++c) m = std::max(m, double(std::abs(a.pixels[i][c] - b.pixels[i][c])));
  return m;
}

// Share of pixels with any alpha: guards against comparing empty pictures.
inline double coverage(const ImageRGBA& img) {
  auto n = std::count_if(img.pixels.begin(), img.pixels.end(),
                         [](const glm::vec4& c) { return c.a > 0.0f; });
  return double(n) / double(std::max<std::size_t>(1, img.pixels.size()));
}

}  // namespace thinvol::test
