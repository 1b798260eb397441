// Helpers of the residency tests (ResidencyTest.cpp: renders and Monte Carlo
// reads against the set; ResidencySetTest.cpp: tightness, crop box, levels,
// large grids): garbled volumes, the reads of a sample, Monte Carlo segments,
// the render comparer and small random scenes.
#pragma once

#include <gtest/gtest.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <random>
#include "TestMeshes.hpp"
#include "TestPhantoms.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/Residency.hpp"

namespace thinvol::residency_test {

using glm::dvec3;
using test::cachedPhantom;

// A copy of v with every voxel outside the set set to `garbage`. The value
// range (statistics) is the original's on purpose: only the voxels change.
inline Volume garbled(const Volume& v, const BrickSet& set, double garbage) {
  Volume g = v;
  const glm::ivec3 d = v.dims();
  const std::vector<std::uint8_t> mask = set.mask();
  const int B = set.brickSize();
  for (int k = 0; k < d.z; ++k)
    for (int j = 0; j < d.y; ++j)
      for (int i = 0; i < d.x; ++i)
        if (!mask[set.key(glm::ivec3(i, j, k) / B)]) g.setVoxel(i, j, k, garbage);
  return g;
}

// Bricks read by the trilinear sample at continuous index s, with the clamp
// of Volume::sampleIndex; with the gradient also those at s ± 0.5.
inline void addReads(dvec3 s, const glm::ivec3& d, bool gradients, const BrickSet& shape,
                     std::vector<std::uint8_t>& mask) {
  auto one = [&](dvec3 q) {
    q = glm::clamp(q, dvec3(0.0), dvec3(d - 1));
    const glm::ivec3 i0 = glm::min(glm::ivec3(glm::floor(q)), d - 1);
    const glm::ivec3 i1 = glm::min(i0 + 1, d - 1);
    for (int c = 0; c < 8; ++c) {
      const glm::ivec3 i((c & 1) ? i1.x : i0.x, (c & 2) ? i1.y : i0.y, (c & 4) ? i1.z : i0.z);
      mask[shape.key(i / shape.brickSize())] = 1;
    }
  };
  one(s);
  if (!gradients) return;
  for (int a = 0; a < 3; ++a) {
    dvec3 h(0.0);
    h[a] = 0.5;
    one(s + h);
    one(s - h);
  }
}

// Clips p + t dirIdx to [0, d - 1] as the renderer does (index space).
inline bool clipIndex(const dvec3& o, const dvec3& dir, const glm::ivec3& d, double& t0,
                      double& t1) {
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-300) {
      if (o[a] < 0.0 || o[a] > d[a] - 1) return false;
      continue;
    }
    double ta = (0.0 - o[a]) / dir[a], tb = (d[a] - 1 - o[a]) / dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 > t0;
}

struct MonteCarlo {
  int fragments = 20000;
  int directions = 8;
  bool gradients = false;
  double thicknessScaleMax = 1.0;  // constant thickness as the renderer does it
  const std::vector<double>* offsets = nullptr;
  double offsetMax = 0.0;
};

// A lower bound of the exact set: random fragments of M_curv (C_p as the
// renderer interpolates it), random unit rays, the segment's ends and
// random points between them, every voxel these samples read.
inline BrickSet monteCarloReads(const Shell& shell, const Volume& v, int brickSize,
                                const MonteCarlo& mc, std::uint32_t seed) {
  BrickSet shape(v.dims(), brickSize);
  std::vector<std::uint8_t> mask(shape.totalBricks(), 0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> faceOf(0, shell.mesh.faces.size() - 1);
  for (int n = 0; n < mc.fragments; ++n) {
    const Face& f = shell.mesh.faces[faceOf(rng)];
    double a = uni(rng), b = uni(rng);
    if (a + b > 1.0) {
      a = 1.0 - a;
      b = 1.0 - b;
    }
    // A few fragments on the corners and edges, where the reach is largest.
    if (n % 7 == 0) {
      a = std::round(a);
      b = std::round(b) * (1.0 - a);
    }
    const dvec3 w(1.0 - a - b, a, b);
    const dvec3 p = w.x * shell.mesh.curved[f[0]] + w.y * shell.mesh.curved[f[1]] +
                    w.z * shell.mesh.curved[f[2]];
    const dvec3 fn =
        faceNormal(shell.mesh.curved[f[0]], shell.mesh.curved[f[1]], shell.mesh.curved[f[2]]);
    const Frame cp = interpolateFrame(shell.frames[f[0]], shell.frames[f[1]], shell.frames[f[2]], w,
                                      fn, nullptr);
    auto lerp = [&](const std::vector<double>& x) {
      return w.x * x[f[0]] + w.y * x[f[1]] + w.z * x[f[2]];
    };
    double front = std::max(0.0, lerp(shell.front)), back = std::max(0.0, lerp(shell.back));
    double offset = mc.offsets ? lerp(*mc.offsets) : 0.0;
    for (int k = 0; k < mc.directions; ++k) {
      dvec3 r(gauss(rng), gauss(rng), gauss(rng));
      r = glm::normalize(r);
      if (k % 4 == 3) {
        // Grazing, where constant thickness reaches furthest: |r·n| in [0, 1/kmax].
        const dvec3 tangent = glm::normalize(r - glm::dot(r, cp.n) * cp.n);
        const double c = (uni(rng) < 0.5 ? -1.0 : 1.0) * uni(rng) / mc.thicknessScaleMax;
        r = std::sqrt(1.0 - c * c) * tangent + c * cp.n;
      }
      double scale = 1.0;
      if (mc.thicknessScaleMax > 1.0)
        scale = 1.0 / std::max(std::abs(glm::dot(r, cp.n)), 1.0 / mc.thicknessScaleMax);
      double o = offset + (k % 2 ? mc.offsetMax : -mc.offsetMax);
      double t0 = o - scale * front, t1 = o + scale * back;
      const dvec3 ai = v.physicalToIndex(p), di = v.physicalToIndex(p + r) - ai;
      if (!clipIndex(ai, di, v.dims(), t0, t1)) continue;
      for (int s = 0; s < 6; ++s) {
        const double t = s == 0 ? t0 : (s == 1 ? t1 : t0 + uni(rng) * (t1 - t0));
        addReads(ai + t * di, v.dims(), mc.gradients, shape, mask);
      }
    }
  }
  std::vector<std::uint64_t> keys;
  for (std::uint64_t k = 0; k < mask.size(); ++k)
    if (mask[k]) keys.push_back(k);
  return BrickSet::fromKeys(v.dims(), brickSize, std::move(keys));
}

// Cameras on M_flat: the --fit view (straight down: r = -n, the segment's
// ends at the full front/back distance), then random perspective and
// orthographic ones from above, below and grazing the plane, w x h.
inline std::vector<Camera> viewCameras(const Shell& shell, int count, std::uint32_t seed,
                                       int w = 64, int h = 48) {
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  const dvec3 c = 0.5 * (lo + hi);
  const double size = glm::length(hi - lo);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double elevations[] = {3.0, 35.0, -40.0, 8.0, 70.0, -12.0, 20.0, 55.0};
  std::vector<Camera> out = {Camera::fit(lo, hi, w, h)};
  for (int i = 1; i < count; ++i) {
    const double e = elevations[(i - 1) % 8] * std::numbers::pi / 180.0;
    const double phi = 2.0 * std::numbers::pi * uni(rng);
    const dvec3 dir(std::cos(e) * std::cos(phi), std::cos(e) * std::sin(phi), std::sin(e));
    Camera cam;
    cam.width = w;
    cam.height = h;
    cam.target = c + dvec3((uni(rng) - 0.5) * 0.5 * (hi.x - lo.x),
                           (uni(rng) - 0.5) * 0.5 * (hi.y - lo.y), 0.0);
    cam.up = std::abs(dir.z) > 0.9 ? dvec3(0, 1, 0) : dvec3(0, 0, 1);
    if (i % 2 == 1) {
      cam.kind = Camera::Kind::Perspective;
      cam.fovYDegrees = 50.0;
      cam.eye = cam.target + (0.35 + 0.9 * uni(rng)) * size * dir;
    } else {
      cam.kind = Camera::Kind::Orthographic;
      cam.orthoWidth = 0.6 * size;
      cam.orthoHeight = cam.orthoWidth * h / w;
      cam.eye = cam.target + 2.0 * size * dir;
    }
    out.push_back(cam);
  }
  return out;
}

struct ModeCase {
  RenderMode mode;
  bool preintegrated = false;
  bool constantThickness = false;
};

// Every mode; dvr also pre-integrated (it samples the segment's ends), and
// constant thickness (segments up to kMaxThicknessScale longer).
inline const std::vector<ModeCase> kAllModes = {
    {RenderMode::Dvr},         {RenderMode::Mip},       {RenderMode::Iso},
    {RenderMode::IsoDistance}, {RenderMode::Dvr, true}, {RenderMode::Iso, false, true}};

inline RenderParams paramsFor(const ModeCase& mc, const PhantomMeta* meta) {
  RenderParams p;
  p.mode = mc.mode;
  p.preintegrated = mc.preintegrated;
  p.constantThickness = mc.constantThickness;
  if (meta) {
    p.tfMin = meta->tfMin;
    p.tfMax = meta->tfMax;
    p.iso = meta->iso;
  }
  // Thin opacity: a DVR ray should go through its whole segment.
  p.opacityScale = 0.15;
  return p;
}

// Renders with the original volume and with one garbled outside the set
// (ResidencyParams::forRender, with `margin`, gradients dropped on request).
class RenderComparer {
 public:
  RenderComparer(const Volume& volume, const Shell& shell, std::vector<Camera> cams,
                 const PhantomMeta* meta)
      : volume_(volume), shell_(shell), cams_(std::move(cams)), meta_(meta) {
    options_.threads = 2;
  }

  struct Result {
    int images = 0, differing = 0;
    std::uint64_t raysHit = 0;
  };

  // stopAtFirst: enough to show that a set is too small.
  Result run(const std::vector<ModeCase>& modes, int brickSize, double garbage, double marginMm,
             bool dropGradients = false, bool stopAtFirst = false) {
    Result out;
    std::vector<std::pair<ResidencyParams, Volume>> garbled;
    for (const ModeCase& mc : modes) {
      const RenderParams p = paramsFor(mc, meta_);
      ResidencyParams rp = ResidencyParams::forRender(p);
      rp.marginMm = marginMm;
      if (dropGradients) rp.gradients = false;
      const Volume* g = nullptr;
      for (auto& [q, v] : garbled)
        if (q.gradients == rp.gradients && q.thicknessScaleMax == rp.thicknessScaleMax) g = &v;
      if (!g) {
        BrickSet set = shellBricks(shell_, rp, sourceLevelOf(volume_), brickSize);
        garbled.emplace_back(rp, residency_test::garbled(volume_, set, garbage));
        g = &garbled.back().second;
      }
      for (std::size_t c = 0; c < cams_.size(); ++c) {
        const ImageRGBA& a = original(mc, c, out.raysHit);
        ImageRGBA b = renderThinCpu(*g, shell_, cams_[c], p, options_);
        ++out.images;
        if (a.pixels != b.pixels) {
          ++out.differing;
          if (stopAtFirst) return out;
        }
      }
    }
    return out;
  }

 private:
  const Volume& volume_;
  const Shell& shell_;
  std::vector<Camera> cams_;
  const PhantomMeta* meta_;
  CpuRenderOptions options_;
  std::map<std::pair<int, std::size_t>, ImageRGBA> originals_;

  const ImageRGBA& original(const ModeCase& mc, std::size_t cam, std::uint64_t& raysHit) {
    const int key = int(mc.mode) * 4 + (mc.preintegrated ? 1 : 0) + (mc.constantThickness ? 2 : 0);
    auto it = originals_.find({key, cam});
    if (it == originals_.end()) {
      CpuRenderStats st;
      ImageRGBA img =
          renderThinCpu(volume_, shell_, cams_[cam], paramsFor(mc, meta_), options_, &st);
      EXPECT_EQ(st.nonFinite, 0u);
      raysHit += st.raysHit;
      it = originals_.emplace(std::make_pair(key, cam), std::move(img)).first;
    }
    return it->second;
  }
};

// ---- the strongest test: renders ----

inline Shell wavySheet(const Volume& v, std::mt19937& rng, double maxLength) {
  const dvec3 c = v.center();
  const dvec3 ext = v.indexToPhysical(dvec3(v.dims() - 1)) - v.indexToPhysical(dvec3(0.0));
  const double size = 0.45 * glm::length(ext);
  const glm::dmat3 R = test::randomRotation(rng);
  MeshPair m = test::gridPair(14, 11, size, 0.8 * size, [&](double u, double w) {
    const dvec3 q(u - 0.5 * size, w - 0.4 * size,
                  0.12 * size * std::sin(6.0 * u / size) * std::cos(4.0 * w / size));
    return c + R * q;
  });
  Shell s = Shell::build(m, 0.0, 0.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (std::size_t i = 0; i < s.vertexCount(); ++i) {
    s.front[i] = uni(rng) < 0.15 ? 0.0 : maxLength * uni(rng);
    s.back[i] = uni(rng) < 0.15 ? 0.0 : maxLength * uni(rng);
  }
  return s;
}

inline Volume randomVolume(glm::ivec3 d, std::mt19937& rng) {
  Volume v(d, VoxelType::U8);
  std::uniform_int_distribution<int> val(0, 200);
  for (int k = 0; k < d.z; ++k)
    for (int j = 0; j < d.y; ++j)
      for (int i = 0; i < d.x; ++i) v.setVoxel(i, j, k, val(rng));
  v.updateStatistics();
  return v;
}

}  // namespace thinvol::residency_test
