// The residency sets: the thin view rendered with every voxel outside the set
// replaced by garbage is bit-identical (and a shrunk set is not), an exact
// analytic oracle on a brick-per-voxel grid, Monte Carlo reads of random
// segments (offsets, constant thickness, painted lengths, anisotropic and
// rotated or sheared grids) inside the set, tightness against a brute-force
// estimate, the crop box, level mapping, and the time of a 1M-vertex shell.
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

namespace thinvol {
namespace {

using glm::dvec3;
using test::cachedPhantom;

// ---- helpers ----

// A copy of v with every voxel outside the set set to `garbage`. The value
// range (statistics) is the original's on purpose: only the voxels change.
Volume garbled(const Volume& v, const BrickSet& set, double garbage) {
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
void addReads(dvec3 s, const glm::ivec3& d, bool gradients, const BrickSet& shape,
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
bool clipIndex(const dvec3& o, const dvec3& dir, const glm::ivec3& d, double& t0, double& t1) {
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
BrickSet monteCarloReads(const Shell& shell, const Volume& v, int brickSize, const MonteCarlo& mc,
                         std::uint32_t seed) {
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
std::vector<Camera> viewCameras(const Shell& shell, int count, std::uint32_t seed, int w = 64,
                                int h = 48) {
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
const std::vector<ModeCase> kAllModes = {{RenderMode::Dvr},       {RenderMode::Mip},
                                         {RenderMode::Iso},       {RenderMode::IsoDistance},
                                         {RenderMode::Dvr, true}, {RenderMode::Iso, false, true}};

RenderParams paramsFor(const ModeCase& mc, const PhantomMeta* meta) {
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
        garbled.emplace_back(rp, thinvol::garbled(volume_, set, garbage));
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

TEST(Residency, PhantomRendersIdenticalWithGarbageOutsideTheSet) {
  for (const char* name : {"scroll", "papyrus", "dome"}) {
    const Phantom& ph = cachedPhantom(name);
    const Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
    RenderComparer cmp(ph.volume, shell, viewCameras(shell, 5, 17), &ph.meta);
    const auto same = cmp.run(kAllModes, 8, 255.0, 0.0);
    EXPECT_EQ(same.differing, 0) << name << ": " << same.differing << " of " << same.images;
    EXPECT_GT(same.raysHit, std::uint64_t(same.images) * 300) << name;
    // The test can fail: with one brick per voxel, the set one voxel thinner
    // (the radius less one voxel) reads garbage in some image.
    const auto shrunk = cmp.run({{RenderMode::Dvr, true}, {RenderMode::Iso}, {RenderMode::Mip}}, 1,
                                255.0, -ph.volume.minSpacing(), false, true);
    EXPECT_GT(shrunk.differing, 0) << name << ": a shrunk set went unnoticed";
    std::printf(
        "[residency] %s: %d images identical, %llu fragments; one voxel thinner: image %d "
        "differs\n",
        name, same.images, static_cast<unsigned long long>(same.raysHit), shrunk.images);
  }
}

// A random volume under a plane, the iso value below nearly every voxel:
// iso hits at the segment's first sample, shaded by a gradient that reads
// half a voxel beyond the trilinear apron. Without the gradient's apron the
// shading changes; with it, nothing does.
TEST(Residency, GradientApronIsRead) {
  std::mt19937 rng(11);
  Volume v({20, 20, 20}, VoxelType::U8);
  std::uniform_int_distribution<int> val(40, 200);
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) v.setVoxel(i, j, k, val(rng));
  v.updateStatistics();
  MeshPair m = test::gridPair(4, 4, 15.0, 15.0,
                              [](double x, double y) { return dvec3(x + 2.1, y + 2.3, 9.3); });
  for (auto& p : m.flat) p += dvec3(2.1, 2.3, 0.0);
  const Shell shell = Shell::build(m, 2.2, 1.7);
  PhantomMeta meta;
  meta.iso = 20.0;
  RenderComparer cmp(v, shell, viewCameras(shell, 4, 5, 32, 32), &meta);
  const std::vector<ModeCase> iso = {{RenderMode::Iso}, {RenderMode::IsoDistance}};
  EXPECT_EQ(cmp.run(iso, 1, 255.0, 0.0).differing, 0);
  EXPECT_GT(cmp.run(iso, 1, 255.0, 0.0, /*dropGradients=*/true).differing, 0);
  // And the trilinear apron: dvr and mip read a voxel beyond the ball.
  const std::vector<ModeCase> other = {{RenderMode::Dvr, true}, {RenderMode::Mip}};
  EXPECT_EQ(cmp.run(other, 1, 255.0, 0.0).differing, 0);
  EXPECT_GT(cmp.run(other, 1, 255.0, -0.8).differing, 0);
}

// ---- geometry with an analytic oracle ----

// A rectangle z = z0, x ∈ [x0, x1], y ∈ [y0, y1] in a grid of anisotropic
// spacing with one brick per voxel: voxel i is resident exactly when the box
// of samples that read it, spacing * [i - a, i + a] ∩ the volume box, lies
// within R of the rectangle (a per-axis distance in this axis-aligned case).
TEST(Residency, ExactAgainstAnalyticDistanceOnAVoxelGrid) {
  const glm::ivec3 d(26, 22, 30);
  const dvec3 spacing(0.7, 1.3, 0.45);
  const dvec3 origin(-3.1, 2.2, 5.0);
  SourceLevel level;
  level.dims = d;
  level.spacing = spacing;
  level.origin = origin;
  const double x0 = origin.x + 4.37, x1 = origin.x + 12.9, y0 = origin.y + 3.11,
               y1 = origin.y + 21.7, z0 = origin.z + 6.173;
  MeshPair m = test::gridPair(3, 4, x1 - x0, y1 - y0,
                              [&](double u, double v) { return dvec3(x0 + u, y0 + v, z0); });
  for (double front : {0.0, 1.13, 2.61}) {
    const double back = 0.37 + 0.5 * front;
    const Shell shell = Shell::build(m, front, back);
    const double R = std::max(front, back);
    for (bool gradients : {false, true}) {
      ResidencyParams p;
      p.gradients = gradients;
      p.slackVoxels = 0.0;
      const BrickSet set = shellBricks(shell, p, level, 1);
      const double a = gradients ? 1.5 : 1.0;
      std::uint64_t expected = 0, mismatches = 0;
      for (int k = 0; k < d.z; ++k)
        for (int j = 0; j < d.y; ++j)
          for (int i = 0; i < d.x; ++i) {
            const dvec3 idx(i, j, k);
            const dvec3 lo = origin + spacing * glm::max(idx - a, dvec3(0.0));
            const dvec3 hi = origin + spacing * glm::min(idx + a, dvec3(d - 1));
            const double dx = std::max({0.0, lo.x - x1, x0 - hi.x});
            const double dy = std::max({0.0, lo.y - y1, y0 - hi.y});
            const double dz = std::max({0.0, lo.z - z0, z0 - hi.z});
            const bool in = dx * dx + dy * dy + dz * dz <= R * R;
            expected += in;
            mismatches += in != set.contains({i, j, k});
          }
      EXPECT_EQ(mismatches, 0u) << "front " << front << " gradients " << gradients;
      EXPECT_EQ(set.size(), expected);
    }
  }
}

// ---- Monte Carlo: every read voxel is in the set ----

// A wavy sheet through the middle of a grid with the given geometry, with
// per-vertex front/back painted (random, some zero).
Shell wavySheet(const Volume& v, std::mt19937& rng, double maxLength) {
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

Volume randomVolume(glm::ivec3 d, std::mt19937& rng) {
  Volume v(d, VoxelType::U8);
  std::uniform_int_distribution<int> val(0, 200);
  for (int k = 0; k < d.z; ++k)
    for (int j = 0; j < d.y; ++j)
      for (int i = 0; i < d.x; ++i) v.setVoxel(i, j, k, val(rng));
  v.updateStatistics();
  return v;
}

TEST(Residency, AnisotropicRotatedAndShearedGrids) {
  std::mt19937 rng(5);
  for (int variant = 0; variant < 3; ++variant) {
    Volume v = randomVolume({34, 30, 26}, rng);
    v.setSpacing({0.6, 1.0, 0.35});
    v.setOrigin({12.5, -40.25, 3.0});
    glm::dmat3 D = variant == 0 ? glm::dmat3(1.0) : test::randomRotation(rng);
    if (variant == 2) D = D * glm::dmat3(dvec3(1, 0, 0), dvec3(0.35, 1, 0), dvec3(-0.2, 0.25, 1));
    v.setDirection(D);
    const Shell shell = wavySheet(v, rng, 2.2);
    for (bool gradients : {false, true})
      for (double kmax : {1.0, kMaxThicknessScale}) {
        ResidencyParams p;
        p.gradients = gradients;
        p.thicknessScaleMax = kmax;
        const BrickSet set = shellBricks(shell, p, sourceLevelOf(v), 4);
        MonteCarlo mc;
        mc.gradients = gradients;
        mc.thicknessScaleMax = kmax;
        const BrickSet reads = monteCarloReads(shell, v, 4, mc, 99u + std::uint32_t(variant));
        EXPECT_TRUE(set.includes(reads)) << "variant " << variant;
        std::printf(
            "[residency] grid %d, gradients %d, scale %.0f: %zu bricks of %llu, Monte Carlo %zu\n",
            variant, int(gradients), kmax, set.size(),
            static_cast<unsigned long long>(set.totalBricks()), reads.size());
        // With constant thickness the bound takes the face's plane for the
        // frame normals' plane (widened by their angle to it), looser on
        // this coarse, strongly curved sheet.
        EXPECT_LE(double(set.size()), (kmax == 1.0 ? 1.2 : 1.3) * double(reads.size()) + 8.0)
            << "variant " << variant;
      }
    // The renders: garbage outside the set never shows, and does one voxel in.
    RenderComparer cmp(v, shell, viewCameras(shell, 4, 41u + std::uint32_t(variant)), nullptr);
    const auto same = cmp.run(
        {{RenderMode::Dvr}, {RenderMode::Mip}, {RenderMode::Iso}, {RenderMode::Iso, false, true}},
        4, 255.0, 0.0);
    EXPECT_EQ(same.differing, 0) << "variant " << variant;
    EXPECT_GT(same.raysHit, 0u);
    EXPECT_GT(cmp.run({{RenderMode::Dvr}, {RenderMode::Iso}, {RenderMode::Mip}}, 1, 255.0,
                      -v.minSpacing(), false, true)
                  .differing,
              0)
        << "variant " << variant;
  }
}

// Front/back painted per vertex on a phantom: renders and Monte Carlo.
TEST(Residency, PaintedFrontAndBack) {
  const Phantom& ph = cachedPhantom("dome");
  Shell shell = Shell::build(ph.mesh, 0.0, 0.0);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (std::size_t i = 0; i < shell.vertexCount(); ++i) {
    const dvec3 x = shell.mesh.curved[i];
    // Smooth strokes plus noise, zero in places: front and back differ.
    shell.front[i] = std::max(0.0, 2.5 * std::sin(0.21 * x.x) * std::cos(0.17 * x.y)) *
                     (uni(rng) < 0.1 ? 0.0 : 1.0);
    shell.back[i] = 0.3 + 1.2 * uni(rng);
  }
  RenderComparer cmp(ph.volume, shell, viewCameras(shell, 4, 3), &ph.meta);
  EXPECT_EQ(cmp.run(kAllModes, 8, 255.0, 0.0).differing, 0);
  for (bool gradients : {false, true}) {
    ResidencyParams p;
    p.gradients = gradients;
    const BrickSet set = shellBricks(shell, p, sourceLevelOf(ph.volume), 8);
    MonteCarlo mc;
    mc.gradients = gradients;
    EXPECT_TRUE(set.includes(monteCarloReads(shell, ph.volume, 8, mc, 12)));
    // Painted lengths give a smaller set than their largest value everywhere.
    Shell uniform = shell;
    std::fill(uniform.front.begin(), uniform.front.end(), 2.5);
    std::fill(uniform.back.begin(), uniform.back.end(), 1.5);
    const BrickSet wide = shellBricks(uniform, p, sourceLevelOf(ph.volume), 8);
    EXPECT_TRUE(wide.includes(set));
    EXPECT_LT(set.size(), wide.size());
  }
}

// Offsets (spec §2: t ∈ [offset - front, offset + back]), which the CPU
// renderer does not take yet: Monte Carlo with the same rule.
TEST(Residency, OffsetsPerVertexAndBound) {
  const Phantom& ph = cachedPhantom("papyrus");
  Shell shell = Shell::build(ph.mesh, 0.6, 0.9);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<double> offsets(shell.vertexCount());
  for (double& o : offsets) o = 1.7 * uni(rng);
  for (double offsetMax : {0.0, 0.8}) {
    ResidencyParams p;
    p.offsets = offsets;
    p.offsetMax = offsetMax;
    const BrickSet set = shellBricks(shell, p, sourceLevelOf(ph.volume), 4);
    MonteCarlo mc;
    mc.offsets = &offsets;
    mc.offsetMax = offsetMax;
    const BrickSet reads = monteCarloReads(shell, ph.volume, 4, mc, 77);
    EXPECT_TRUE(set.includes(reads));
    ResidencyParams none;
    const BrickSet without = shellBricks(shell, none, sourceLevelOf(ph.volume), 4);
    EXPECT_TRUE(set.includes(without));
    EXPECT_GT(set.size(), without.size());
  }
}

// ---- tightness ----

TEST(Residency, ScrollSetIsTightAgainstBruteForce) {
  const Phantom& ph = cachedPhantom("scroll");
  const Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  const SourceLevel level = sourceLevelOf(ph.volume);
  for (int B : {4, 8, 16}) {
    ResidencyParams p;
    const BrickSet set = shellBricks(shell, p, level, B);
    MonteCarlo mc;
    mc.fragments = 60000;
    const BrickSet reads = monteCarloReads(shell, ph.volume, B, mc, 31);
    // The shell's bounding box, what a naive streamer would load.
    glm::dvec3 lo, hi;
    shell.curvedBounds(lo, hi);
    const double r = std::max(ph.meta.front, ph.meta.back);
    const BrickSet box = boxBricks({lo - r, hi + r}, p, level, B);
    const ResidencyStats st = set.stats(bytesPerVoxel(ph.volume.type()));
    std::printf(
        "[residency] scroll, bricks of %d: %llu of %llu bricks (%.2f %%, %.1f KiB), brute force "
        "%zu, shell bounding box %zu\n",
        B, static_cast<unsigned long long>(st.bricks),
        static_cast<unsigned long long>(st.totalBricks), 100.0 * st.fraction, st.bytes / 1024.0,
        reads.size(), box.size());
    EXPECT_TRUE(set.includes(reads));
    EXPECT_LE(double(set.size()), 1.08 * double(reads.size())) << "bricks of " << B;
    EXPECT_LT(set.size(), box.size()) << "bricks of " << B;
  }
}

// ---- the classical view's crop box ----

TEST(Residency, CropBoxBricks) {
  const Phantom& ph = cachedPhantom("papyrus");
  const SourceLevel level = sourceLevelOf(ph.volume);
  const dvec3 a = ph.volume.indexToPhysical(dvec3(20.3, 11.6, 7.2));
  const dvec3 b = ph.volume.indexToPhysical(dvec3(87.5, 60.1, 30.9));
  const Box crop{glm::min(a, b), glm::max(a, b)};
  ResidencyParams p;
  const BrickSet set = boxBricks(crop, p, level, 8);
  // Identity direction, unit spacing: samples in [20.3, 87.5] read voxels
  // [20, 88], bricks 2..11 along x; [11.6, 60.1] -> [11, 61], 1..7; [7.2,
  // 30.9] -> [7, 31], 0..3.
  EXPECT_EQ(set.size(), std::size_t(10 * 7 * 4));
  EXPECT_TRUE(set.contains({2, 1, 0}) && set.contains({11, 7, 3}));
  EXPECT_FALSE(set.contains({1, 1, 0}) || set.contains({12, 7, 3}));
  // Renders of the classical view with that crop are the same with garbage.
  RenderParams rp;
  rp.crop = crop;
  rp.tfMin = ph.meta.tfMin;
  rp.tfMax = ph.meta.tfMax;
  rp.opacityScale = 0.2;
  const Volume g = garbled(ph.volume, set, 255.0);
  Camera cam = test::classicalTestCamera(ph.volume);
  cam.width = 64;
  cam.height = 48;
  for (RenderMode m : {RenderMode::Dvr, RenderMode::Mip, RenderMode::Iso}) {
    rp.mode = m;
    const RenderParams use = rp;
    ResidencyParams q = ResidencyParams::forRender(use);
    const Volume& vol = q.gradients ? garbled(ph.volume, boxBricks(crop, q, level, 8), 255.0) : g;
    EXPECT_EQ(renderClassicalCpu(ph.volume, nullptr, cam, use).pixels,
              renderClassicalCpu(vol, nullptr, cam, use).pixels)
        << toString(m);
  }
  // A rotated grid: random points of crop ∩ box read only bricks of the set.
  Volume v({40, 36, 30}, VoxelType::U8);
  std::mt19937 rng(2);
  v.setDirection(test::randomRotation(rng));
  v.setSpacing({0.8, 0.5, 1.1});
  const dvec3 c = v.center();
  const Box rc{c - dvec3(6.0, 4.0, 5.0), c + dvec3(3.0, 7.0, 2.5)};
  const BrickSet rs = boxBricks(rc, p, sourceLevelOf(v), 4);
  BrickSet shape(v.dims(), 4);
  std::vector<std::uint8_t> mask(shape.totalBricks(), 0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int i = 0; i < 200000; ++i) {
    const dvec3 q = rc.lo + dvec3(uni(rng), uni(rng), uni(rng)) * (rc.hi - rc.lo);
    const dvec3 idx = v.physicalToIndex(q);
    if (glm::any(glm::lessThan(idx, dvec3(0.0))) ||
        glm::any(glm::greaterThan(idx, dvec3(v.dims() - 1))))
      continue;
    addReads(idx, v.dims(), false, shape, mask);
  }
  std::vector<std::uint64_t> keys;
  for (std::uint64_t k = 0; k < mask.size(); ++k)
    if (mask[k]) keys.push_back(k);
  const BrickSet reads = BrickSet::fromKeys(v.dims(), 4, keys);
  EXPECT_TRUE(rs.includes(reads));
  EXPECT_LE(double(rs.size()), 1.15 * double(reads.size()));
}

// ---- levels ----

TEST(Residency, CoarserLevelsByPhysicalCoordinates) {
  const Phantom& ph = cachedPhantom("scroll");
  const Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  const SourceLevel fine = sourceLevelOf(ph.volume);
  ResidencyParams p;
  p.gradients = true;
  const BrickSet f = shellBricks(shell, p, fine, 8);
  SourceLevel coarse = fine;
  for (int l = 1; l <= 2; ++l) {
    // OME-Zarr style: twice the spacing, the first voxel centre half a
    // (previous level's) voxel in; odd sizes reach past the fine box.
    coarse.dims = (coarse.dims + 1) / 2;
    coarse.origin += 0.5 * coarse.spacing;
    coarse.spacing *= 2.0;
    const BrickSet mapped = levelBricks(f, fine, p, coarse, 8, shellReach(shell, p));
    const BrickSet exact = shellBricks(shell, p, coarse, 8);
    EXPECT_TRUE(mapped.includes(exact)) << "level " << l;
    EXPECT_LE(mapped.size(), 2 * exact.size() + 4) << "level " << l;
    std::printf("[residency] scroll level %d: mapped %zu bricks, direct %zu, of %llu\n", l,
                mapped.size(), exact.size(), static_cast<unsigned long long>(exact.totalBricks()));
  }
  // The same geometry maps onto itself as a superset.
  EXPECT_TRUE(levelBricks(f, fine, p, fine, 8, shellReach(shell, p)).includes(f));
}

// A grid too large for the dense bitset (2^35 bricks) takes the hash sets:
// the same bricks, by coordinates, as a small grid holding the same shell.
TEST(Residency, HugeGridsMatchSmallOnes) {
  std::mt19937 rng(21);
  SourceLevel small;
  small.dims = {48, 40, 44};
  small.spacing = {0.5, 0.5, 0.75};
  small.origin = {-4.0, 1.0, 2.0};
  SourceLevel huge = small;
  huge.dims = {16384, 16384, 8192};
  Volume v(small.dims, VoxelType::U8);
  v.setSpacing(small.spacing);
  v.setOrigin(small.origin);
  const Shell shell = wavySheet(v, rng, 1.5);
  ResidencyParams p;
  p.threads = 2;
  for (bool gradients : {false, true}) {
    p.gradients = gradients;
    const BrickSet a = shellBricks(shell, p, small, 4), b = shellBricks(shell, p, huge, 4);
    ASSERT_GT(a.size(), 0u);
    EXPECT_EQ(a.size(), b.size());
    bool same = true;
    for (std::uint64_t k : a.keys()) same = same && b.contains(a.brick(k));
    EXPECT_TRUE(same);
    // Mapped onto the huge level as well.
    const BrickSet m = levelBricks(a, small, p, huge, 8, shellReach(shell, p));
    EXPECT_GT(m.size(), 0u);
    for (std::uint64_t k : b.keys()) same = same && m.contains(b.brick(k) / 2);
    EXPECT_TRUE(same);
  }
}

TEST(Residency, BrickSetBasics) {
  BrickSet s = BrickSet::fromKeys({70, 33, 17}, 16, {5, 3, 5, 29});
  EXPECT_EQ(s.grid(), glm::ivec3(5, 3, 2));
  EXPECT_EQ(s.size(), 3u);
  EXPECT_EQ(s.brick(29), glm::ivec3(4, 2, 1));
  EXPECT_TRUE(s.contains({3, 0, 0}));
  EXPECT_FALSE(s.contains({4, 0, 0}) || s.contains({-1, 0, 0}) || s.contains({5, 0, 0}));
  EXPECT_EQ(s.voxelHi({4, 2, 1}), glm::ivec3(70, 33, 17));
  const ResidencyStats st = s.stats(2);
  EXPECT_EQ(st.totalBricks, 30u);
  EXPECT_EQ(st.bytes, 3u * 16 * 16 * 16 * 2);
  EXPECT_EQ(st.voxels, 16u * 16 * 16 * 2 + 6u * 1 * 1);
  EXPECT_EQ(s.mask()[29], 1);
  EXPECT_TRUE(BrickSet::all({70, 33, 17}, 16).includes(s));
  EXPECT_EQ(s.united(BrickSet::fromKeys({70, 33, 17}, 16, {0})).size(), 4u);
}

// ---- a large shell: time only ----

TEST(Residency, LargeSpiralShellTiming) {
  // A 14376 x 7888 x 8096 scan at 7.91 µm, bricks of 32, and a 1M-vertex
  // spiral sheet along z (the scroll's axis), 10 windings, ±10 voxels.
  const double s = 0.00791;
  SourceLevel level;
  level.dims = {14376, 7888, 8096};
  level.spacing = dvec3(s);
  const dvec3 centre = 0.5 * dvec3(level.dims) * s;
  const int nu = 4000, nv = 250;
  const double r0 = 4.0, r1 = 29.0, turns = 10.0;
  const double z0 = 0.05 * level.dims.z * s, z1 = 0.95 * level.dims.z * s;
  Shell shell;
  shell.mesh.curved.reserve(std::size_t(nu + 1) * (nv + 1));
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const double t = double(i) / nu, th = 2.0 * std::numbers::pi * turns * t;
      const double r = r0 + (r1 - r0) * t;
      shell.mesh.curved.emplace_back(centre.x + r * std::cos(th), centre.y + 0.9 * r * std::sin(th),
                                     z0 + (z1 - z0) * j / nv);
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const std::uint32_t a = std::uint32_t(j * (nu + 1) + i), b = a + 1,
                          c = a + std::uint32_t(nu + 1) + 1, d = a + std::uint32_t(nu + 1);
      shell.mesh.faces.push_back({a, b, c});
      shell.mesh.faces.push_back({a, c, d});
    }
  shell.front.assign(shell.mesh.curved.size(), 10 * s);
  shell.back.assign(shell.mesh.curved.size(), 10 * s);
  ResidencyParams p;
  p.gradients = true;
  const auto t0 = std::chrono::steady_clock::now();
  const BrickSet set = shellBricks(shell, p, level, 32);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ResidencyStats st = set.stats(2);
  std::printf(
      "[residency] %zu vertices, %zu faces on %dx%dx%d, bricks of 32: %.3f s, %llu of %llu bricks "
      "(%.2f %%), %.2f GiB of uint16\n",
      shell.vertexCount(), shell.mesh.faces.size(), level.dims.x, level.dims.y, level.dims.z, sec,
      static_cast<unsigned long long>(st.bricks), static_cast<unsigned long long>(st.totalBricks),
      100.0 * st.fraction, st.bytes / double(1ull << 30));
  // A naive streamer would load the shell's bounding box: nearly everything.
  glm::dvec3 lo, hi;
  shell.curvedBounds(lo, hi);
  std::uint64_t box = 1;
  for (int a = 0; a < 3; ++a) {
    const double r = 10 * s + 1.5 * s, b = 32 * s;
    const int b0 = std::max(0, int(std::floor((lo[a] - r) / b)));
    const int b1 = std::min(set.grid()[a] - 1, int(std::floor((hi[a] + r) / b)));
    box *= std::uint64_t(b1 - b0 + 1);
  }
  std::printf("[residency] the shell's bounding box: %llu bricks (%.1f %%)\n",
              static_cast<unsigned long long>(box), 100.0 * double(box) / double(st.totalBricks));
  EXPECT_GT(st.bricks, 0u);
  EXPECT_LT(st.fraction, 0.1);
  EXPECT_LT(double(st.bricks), 0.25 * double(box));
}

}  // namespace
}  // namespace thinvol
