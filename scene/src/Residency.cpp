// The residency sets: which bricks the thin view (any camera) or the
// classical view's crop box can read. Everything is exact up to rounding
// (covered by ResidencyParams::slackVoxels): each face of M_curv, split only
// where its radius varies, is a triangle T with a radius R; a brick is
// resident when T ⊕ B(R) meets its sample box (the index box of voxel
// centres a sample must lie in to read one of the brick's voxels, a
// parallelepiped in physical space), decided by the separating-axis test and
// the closest features of the two convex polytopes.
#include "scene/Residency.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <iterator>
#include <limits>
#include <memory>
#include <thread>

#include "ResidencyGeometry.hpp"
#include "ResidencyMarking.hpp"
#include "scene/Check.hpp"

namespace thinvol {

using glm::dvec3;

ResidencyParams ResidencyParams::forRender(const RenderParams& p) {
  ResidencyParams r;
  r.gradients = p.mode == RenderMode::Iso || p.mode == RenderMode::IsoDistance;
  r.thicknessScaleMax = p.constantThickness ? kMaxThicknessScale : 1.0;
  return r;
}

SourceLevel sourceLevelOf(const Volume& volume, int chunk) {
  SourceLevel l;
  l.dims = volume.dims();
  l.chunk = glm::min(glm::ivec3(chunk), volume.dims());
  l.spacing = volume.spacing();
  l.origin = volume.origin();
  l.direction = volume.direction();
  return l;
}

namespace {

using namespace residency;

// One piece of a face: the triangle, the radius of its swept ball and,
// with constant thickness, a slab q·slabN ∈ [slabLo, slabHi] that its
// samples cannot leave (slabN zero: none).
struct Piece {
  std::array<dvec3, 3> v;
  double ballR = 0.0;
  dvec3 slabN{0.0};
  double slabLo = 0.0, slabHi = 0.0;
};

struct Rasteriser {
  const LevelMap& lm;
  int B;
  double apron, slack;

  template <class Marker>
  void piece(const Piece& pc, Marker& marker) const {
    const Triangle t(pc.v);
    std::array<dvec3, 3> u;
    for (int k = 0; k < 3; ++k) u[std::size_t(k)] = lm.mInv * pc.v[std::size_t(k)];
    const dvec3 ext = pc.ballR * lm.perMm;
    const dvec3 lo = glm::min(glm::min(u[0], u[1]), u[2]) - ext;
    const dvec3 hi = glm::max(glm::max(u[0], u[1]), u[2]) + ext;
    glm::ivec3 b0, b1;
    for (int a = 0; a < 3; ++a)
      if (!brickRange(lo[a], hi[a], lm.dims[a], B, apron, slack, b0[a], b1[a])) return;
    const glm::ivec3 grid = (lm.dims + B - 1) / B;
    // With orthogonal axes, frame coordinates make the brick's sample box
    // axis-aligned: the bounding sphere rejects, the plane rejects, the
    // vertices and the point of T closest to the box's centre accept, and
    // only the rest takes the exact test.
    std::array<dvec3, 3> f;
    const bool hasSlab = glm::dot(pc.slabN, pc.slabN) > 0.0;
    dvec3 fc(0.0), fn(0.0), fs(0.0);
    double fr = 0.0;
    if (lm.orthogonal) {
      for (int k = 0; k < 3; ++k) f[std::size_t(k)] = lm.toFrame * pc.v[std::size_t(k)];
      fc = (f[0] + f[1] + f[2]) / 3.0;
      for (const dvec3& q : f) fr = std::max(fr, glm::length(q - fc));
      fn = lm.toFrame * t.unitN;
      fs = lm.toFrame * pc.slabN;
    }
    const double r2 = pc.ballR * pc.ballR, reject = (pc.ballR + fr) * (pc.ballR + fr);
    for (int bz = b0.z; bz <= b1.z; ++bz) {
      double zlo, zhi;
      sampleInterval(bz, lm.dims.z, B, apron, slack, zlo, zhi);
      for (int by = b0.y; by <= b1.y; ++by) {
        double ylo, yhi;
        sampleInterval(by, lm.dims.y, B, apron, slack, ylo, yhi);
        for (int bx = b0.x; bx <= b1.x; ++bx) {
          const std::uint64_t key =
              (std::uint64_t(bz) * std::uint64_t(grid.y) + std::uint64_t(by)) *
                  std::uint64_t(grid.x) +
              std::uint64_t(bx);
          if (marker.has(key)) continue;
          double xlo, xhi;
          sampleInterval(bx, lm.dims.x, B, apron, slack, xlo, xhi);
          const dvec3 rlo(xlo, ylo, zlo), rhi(xhi, yhi, zhi);
          if (lm.orthogonal) {
            const dvec3 flo = rlo * lm.spacing, fhi = rhi * lm.spacing;
            auto d2 = [&](const dvec3& q) {
              const dvec3 g = glm::max(glm::max(flo - q, q - fhi), dvec3(0.0));
              return glm::dot(g, g);
            };
            if (d2(fc) > reject) continue;
            const dvec3 centre = 0.5 * (flo + fhi), half = 0.5 * (fhi - flo);
            if (t.hasNormal &&
                std::abs(glm::dot(centre - f[0], fn)) > pc.ballR + glm::dot(glm::abs(fn), half))
              continue;
            if (hasSlab) {
              const double c = glm::dot(centre, fs), r = glm::dot(glm::abs(fs), half);
              if (c - r > pc.slabHi || c + r < pc.slabLo) continue;
            }
            if (std::min({d2(f[0]), d2(f[1]), d2(f[2])}) <= r2) {
              marker.mark(key);
              continue;
            }
            // Alternating projections between the box and T from the box's
            // centre: each pair of points within R accepts (a witness), each
            // direction between them along which the two lie more than R
            // apart rejects (a separating axis); they converge to the
            // closest pair, so a few steps settle all but near-ties.
            int verdict = 0;  // 1 in, -1 out
            dvec3 q = closestOnTriangle(centre, f[0], f[1], f[2]);
            for (int it = 0; it < 6 && verdict == 0 && std::isfinite(q.x); ++it) {
              const dvec3 b = glm::clamp(q, flo, fhi), d = q - b;
              const double dd = glm::dot(d, d);
              if (dd <= r2) {
                verdict = 1;
                break;
              }
              const double boxMax = glm::dot(centre, d) + glm::dot(half, glm::abs(d));
              const double triMin =
                  std::min({glm::dot(f[0], d), glm::dot(f[1], d), glm::dot(f[2], d)});
              if (triMin - boxMax > pc.ballR * std::sqrt(dd)) verdict = -1;
              q = closestOnTriangle(b, f[0], f[1], f[2]);
            }
            if (verdict == 1) marker.mark(key);
            if (verdict != 0) continue;
          } else {
            const Box3 q = physicalBox(lm, rlo, rhi);
            const dvec3 c = q.corner + 0.5 * (q.edge[0] + q.edge[1] + q.edge[2]);
            // The plane of T: the cheap test that rejects most of the bounding box.
            if (t.hasNormal) {
              const double r = 0.5 * (std::abs(glm::dot(q.edge[0], t.unitN)) +
                                      std::abs(glm::dot(q.edge[1], t.unitN)) +
                                      std::abs(glm::dot(q.edge[2], t.unitN)));
              if (std::abs(glm::dot(c - t.v[0], t.unitN)) > pc.ballR + r) continue;
            }
            if (hasSlab) {
              const double cs = glm::dot(c, pc.slabN);
              const double r = 0.5 * (std::abs(glm::dot(q.edge[0], pc.slabN)) +
                                      std::abs(glm::dot(q.edge[1], pc.slabN)) +
                                      std::abs(glm::dot(q.edge[2], pc.slabN)));
              if (cs - r > pc.slabHi || cs + r < pc.slabLo) continue;
            }
            bool inside = false;
            for (const dvec3& p : u)
              inside = inside || (glm::all(glm::greaterThanEqual(p, rlo)) &&
                                  glm::all(glm::lessThanEqual(p, rhi)));
            const dvec3 near = lm.mInv * closestOnTriangle(c, t.v[0], t.v[1], t.v[2]);
            inside = inside || (glm::all(glm::greaterThanEqual(near, rlo)) &&
                                glm::all(glm::lessThanEqual(near, rhi)));
            if (inside) {
              marker.mark(key);
              continue;
            }
          }
          if (withinDistance(t, physicalBox(lm, rlo, rhi), lm, pc.ballR)) marker.mark(key);
        }
      }
    }
  }
};

// Per vertex: the reach of its segment along any ray, |offset| + max(front,
// back), before the constant-thickness scale.
struct ShellRadii {
  const Shell& shell;
  const ResidencyParams& p;
  double at(const Face& f, const dvec3& w) const {
    auto lerp = [&](const std::vector<double>& v) {
      return w.x * v[f[0]] + w.y * v[f[1]] + w.z * v[f[2]];
    };
    double o = p.offsets.empty()
                   ? 0.0
                   : w.x * p.offsets[f[0]] + w.y * p.offsets[f[1]] + w.z * p.offsets[f[2]];
    return std::abs(o) + std::max(0.0, p.offsetMax) +
           std::max({0.0, lerp(shell.front), lerp(shell.back)});
  }
};

// With constant thickness a sample lies within its front/back of the
// fragment along the frame normal n (|t r·n| <= front, back: the scale is
// 1 / |r·n|, capped), however far it reaches sideways. The frame normals of
// a face, when every one lies within 90° of its normal n_F (so that the
// interpolated n never falls back at a fold, spec §2): then n at a point of
// a piece lies in the spherical triangle of the piece's corner normals.
bool faceFrameNormals(const Shell& shell, const Face& f, const dvec3& faceN,
                      std::array<dvec3, 3>& n, double& chord) {
  if (shell.frames.size() != shell.vertexCount() || !(glm::length(faceN) > 0.0)) return false;
  const dvec3 u = glm::normalize(faceN);
  double lo = 1.0, hi = -1.0;
  for (int k = 0; k < 3; ++k) {
    n[std::size_t(k)] = shell.frames[f[std::size_t(k)]].n;
    const double c = glm::dot(n[std::size_t(k)], u);
    lo = std::min(lo, c);
    hi = std::max(hi, c);
  }
  const double cosMin = lo > 0.0 ? lo : (hi < 0.0 ? -hi : -1.0);
  if (!(cosMin > shell.tolerances.zeroNormal)) return false;
  chord = std::sqrt(std::max(0.0, 2.0 - 2.0 * std::min(1.0, cosMin)));
  return true;
}

template <class Marker>
void rasteriseFaces(const Shell& shell, const ResidencyParams& p, const LevelMap& lm,
                    const Rasteriser& ras, std::atomic<std::size_t>& next, Marker& marker) {
  const auto& faces = shell.mesh.faces;
  const auto& X = shell.mesh.curved;
  const double kmax = std::max(1.0, p.thicknessScaleMax);
  const double minSpacing = 1.0 / std::max({lm.perMm.x, lm.perMm.y, lm.perMm.z});
  const double tol = p.radiusTolerance > 0.0 ? p.radiusTolerance : 0.5 * minSpacing;
  const ShellRadii radii{shell, p};
  constexpr std::size_t kBlock = 256;
  std::vector<dvec3> gridPos;
  std::vector<double> gridR;
  std::vector<dvec3> gridN;
  for (std::size_t start = next.fetch_add(kBlock); start < faces.size();
       start = next.fetch_add(kBlock)) {
    const std::size_t end = std::min(faces.size(), start + kBlock);
    for (std::size_t fi = start; fi < end; ++fi) {
      const Face& f = faces[fi];
      const std::array<dvec3, 3> v = {X[f[0]] - lm.origin, X[f[1]] - lm.origin,
                                      X[f[2]] - lm.origin};
      bool finite = true;
      for (const dvec3& q : v)
        finite = finite && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
      if (!finite) continue;
      std::array<dvec3, 3> fnormals = {dvec3(0.0), dvec3(0.0), dvec3(0.0)};
      double chord = 0.0;
      const bool slab =
          kmax > 1.0 && faceFrameNormals(shell, f, faceNormal(v[0], v[1], v[2]), fnormals, chord);
      // Split where the radius varies (each piece takes the largest at its
      // corners: the reach is convex in the barycentrics) and where the face
      // spans many bricks (its bounding box would be mostly empty).
      double rMin = std::numeric_limits<double>::infinity(), rMax = 0.0;
      for (int k = 0; k < 3; ++k) {
        dvec3 w(0.0);
        w[k] = 1.0;
        const double r = radii.at(f, w);
        rMin = std::min(rMin, r);
        rMax = std::max(rMax, r);
      }
      dvec3 uLo(std::numeric_limits<double>::infinity()), uHi(-uLo);
      for (const dvec3& q : v) {
        const dvec3 u = lm.mInv * q;
        uLo = glm::min(uLo, u);
        uHi = glm::max(uHi, u);
      }
      const double spanBricks = std::max({uHi.x - uLo.x, uHi.y - uLo.y, uHi.z - uLo.z}) / ras.B;
      // With constant thickness also where the frame normals turn: the slab
      // of a piece is widened by their angle to its mean.
      const double turn = slab ? std::min(8.0, kmax * rMax * chord / tol) : 0.0;
      const double split = std::max({kmax * (rMax - rMin) / tol, spanBricks / 4.0, turn});
      const int m = int(std::clamp(std::ceil(split), 1.0, 1024.0));
      auto normalAt = [&](const dvec3& w) {
        return glm::normalize(w.x * fnormals[0] + w.y * fnormals[1] + w.z * fnormals[2]);
      };
      auto makePiece = [&](const dvec3& a, const dvec3& b, const dvec3& c, double r,
                           const dvec3* na, const dvec3* nb, const dvec3* nc) {
        Piece pc;
        pc.v = {a, b, c};
        pc.ballR = std::max(0.0, kmax * r + p.marginMm);
        if (slab) {
          const dvec3 mean = glm::normalize(*na + *nb + *nc);
          double cosMin = 1.0;
          for (const dvec3* q : {na, nb, nc}) cosMin = std::min(cosMin, glm::dot(mean, *q));
          if (cosMin > 0.0) {
            const double delta = std::sqrt(std::max(0.0, 2.0 - 2.0 * std::min(1.0, cosMin)));
            const double w = std::max(0.0, r * (1.0 + kmax * delta) + p.marginMm);
            const double pa = glm::dot(a, mean), pb = glm::dot(b, mean), pcd = glm::dot(c, mean);
            pc.slabN = mean;
            pc.slabLo = std::min({pa, pb, pcd}) - w;
            pc.slabHi = std::max({pa, pb, pcd}) + w;
          }
        }
        ras.piece(pc, marker);
      };
      if (m == 1) {
        makePiece(v[0], v[1], v[2], rMax, &fnormals[0], &fnormals[1], &fnormals[2]);
        continue;
      }
      // The barycentric grid of (m + 1)(m + 2) / 2 points, row i (w0 = 1 - (i + j) / m).
      gridPos.clear();
      gridR.clear();
      gridN.clear();
      for (int i = 0; i <= m; ++i)
        for (int j = 0; i + j <= m; ++j) {
          const dvec3 w(double(m - i - j) / m, double(i) / m, double(j) / m);
          gridPos.push_back(w.x * v[0] + w.y * v[1] + w.z * v[2]);
          gridR.push_back(radii.at(f, w));
          gridN.push_back(slab ? normalAt(w) : dvec3(0.0));
        }
      auto id = [&](int i, int j) { return std::size_t(i * (m + 1) - i * (i - 1) / 2 + j); };
      for (int i = 0; i < m; ++i)
        for (int j = 0; i + j < m; ++j) {
          const std::size_t a = id(i, j), b = id(i + 1, j), c = id(i, j + 1);
          makePiece(gridPos[a], gridPos[b], gridPos[c], std::max({gridR[a], gridR[b], gridR[c]}),
                    &gridN[a], &gridN[b], &gridN[c]);
          if (i + j + 1 < m) {
            const std::size_t d = id(i + 1, j + 1);
            makePiece(gridPos[b], gridPos[d], gridPos[c], std::max({gridR[b], gridR[d], gridR[c]}),
                      &gridN[b], &gridN[d], &gridN[c]);
          }
        }
    }
  }
}

int threadCount(const ResidencyParams& p, std::size_t work) {
  const int hw = int(std::max(1u, std::thread::hardware_concurrency()));
  const int n = p.threads > 0 ? p.threads : hw;
  return int(std::clamp<std::size_t>(work / 4096 + 1, 1, std::size_t(n)));
}

}  // namespace

BrickSet shellBricks(const Shell& shell, const ResidencyParams& params, const SourceLevel& level,
                     int brickSize) {
  CHECK(brickSize > 0);
  CHECK(shell.front.size() == shell.vertexCount() && shell.back.size() == shell.vertexCount());
  CHECK(params.offsets.empty() || params.offsets.size() == shell.vertexCount());
  const LevelMap lm(level);
  BrickSet empty(level.dims, brickSize);
  const Rasteriser ras{lm, brickSize, apronVoxels(params), std::max(0.0, params.slackVoxels)};
  std::atomic<std::size_t> next{0};
  const int n = threadCount(params, shell.mesh.faces.size());
  if (empty.totalBricks() <= kDenseLimit) {
    DenseBits bits(empty.totalBricks());
    auto work = [&]() {
      DenseRef ref{&bits};
      rasteriseFaces(shell, params, lm, ras, next, ref);
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < n; ++i) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    return BrickSet::fromKeys(level.dims, brickSize, bits.keys());
  }
  std::vector<KeySet> sets(static_cast<std::size_t>(n));
  std::vector<std::thread> pool;
  for (int i = 1; i < n; ++i)
    pool.emplace_back(
        [&, i]() { rasteriseFaces(shell, params, lm, ras, next, sets[std::size_t(i)]); });
  rasteriseFaces(shell, params, lm, ras, next, sets[0]);
  for (auto& t : pool) t.join();
  std::vector<std::uint64_t> keys;
  for (const KeySet& s : sets) s.appendTo(keys);
  return BrickSet::fromKeys(level.dims, brickSize, std::move(keys));
}

BrickSet boxBricks(const Box& box, const ResidencyParams& params, const SourceLevel& level,
                   int brickSize) {
  CHECK(brickSize > 0);
  const LevelMap lm(level);
  BrickSet out(level.dims, brickSize);
  const double margin = params.marginMm;
  const dvec3 lo = box.lo - margin - lm.origin, hi = box.hi + margin - lm.origin;
  if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) return out;
  const double apron = apronVoxels(params), slack = std::max(0.0, params.slackVoxels);
  dvec3 uLo(std::numeric_limits<double>::infinity()), uHi(-uLo);
  for (int c = 0; c < 8; ++c) {
    const dvec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
    const dvec3 u = lm.mInv * p;
    uLo = glm::min(uLo, u);
    uHi = glm::max(uHi, u);
  }
  glm::ivec3 b0, b1;
  for (int a = 0; a < 3; ++a)
    if (!brickRange(uLo[a], uHi[a], level.dims[a], brickSize, apron, slack, b0[a], b1[a]))
      return out;
  // With a rotated direction the index box of the crop box is loose: the
  // exact test of the two boxes (separating axes: 3 + 3 face normals, 9
  // edge pairs) trims it.
  const dvec3 center = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  auto separated = [&](const Box3& q, const dvec3& n) {
    if (!(glm::dot(n, n) > 1e-24)) return false;
    const dvec3 qc = q.corner + 0.5 * (q.edge[0] + q.edge[1] + q.edge[2]);
    const double qr = 0.5 * (std::abs(glm::dot(q.edge[0], n)) + std::abs(glm::dot(q.edge[1], n)) +
                             std::abs(glm::dot(q.edge[2], n)));
    const double br = half.x * std::abs(n.x) + half.y * std::abs(n.y) + half.z * std::abs(n.z);
    return std::abs(glm::dot(qc - center, n)) > qr + br;
  };
  std::vector<std::uint64_t> keys;
  for (int bz = b0.z; bz <= b1.z; ++bz)
    for (int by = b0.y; by <= b1.y; ++by)
      for (int bx = b0.x; bx <= b1.x; ++bx) {
        const glm::ivec3 b(bx, by, bz);
        dvec3 rlo, rhi;
        for (int a = 0; a < 3; ++a)
          sampleInterval(b[a], level.dims[a], brickSize, apron, slack, rlo[a], rhi[a]);
        const Box3 q = physicalBox(lm, rlo, rhi);
        bool apart = false;
        for (int a = 0; a < 3 && !apart; ++a) {
          dvec3 e(0.0);
          e[a] = 1.0;
          apart = separated(q, e) || separated(q, lm.faceN[std::size_t(a)]);
          for (int k = 0; k < 3 && !apart; ++k) {
            dvec3 f(0.0);
            f[k] = 1.0;
            apart = separated(q, glm::cross(lm.axis[std::size_t(a)], f));
          }
        }
        if (!apart) keys.push_back(out.key(b));
      }
  return BrickSet::fromKeys(level.dims, brickSize, std::move(keys));
}

double shellReach(const Shell& shell, const ResidencyParams& params) {
  CHECK(params.offsets.empty() || params.offsets.size() == shell.vertexCount());
  double r = 0.0;
  for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
    const double o = params.offsets.empty() ? 0.0 : std::abs(params.offsets[v]);
    r = std::max(r, o + std::max({0.0, shell.front[v], shell.back[v]}));
  }
  r += std::max(0.0, params.offsetMax);
  return std::max(0.0, std::max(1.0, params.thicknessScaleMax) * r + params.marginMm);
}

BrickSet levelBricks(const BrickSet& fine, const SourceLevel& fineLevel,
                     const ResidencyParams& params, const SourceLevel& level, int brickSize,
                     double reachMm) {
  CHECK(brickSize > 0);
  CHECK(fine.dims() == fineLevel.dims);
  const LevelMap lf(fineLevel), lc(level);
  BrickSet out(level.dims, brickSize);
  const double apron = apronVoxels(params), slack = std::max(0.0, params.slackVoxels);
  const glm::dmat3 T = lc.mInv * lf.m;  // fine index -> coarse index (linear part)
  const dvec3 t0 = lc.mInv * (lf.origin - lc.origin);
  // Where the other level's box reaches beyond this one's (half a voxel or
  // so, by how the pyramid was made), it samples what the fine set does not
  // cover: a segment leaving the fine box through a fine brick on that face
  // goes on for at most its length, 2 reachMm.
  const dvec3 fd = dvec3(fineLevel.dims - glm::ivec3(1));
  dvec3 overLo(0.0), overHi(0.0);  // overhang per side, fine index units
  for (int c = 0; c < 8; ++c) {
    const dvec3 q((c & 1) ? level.dims.x - 1 : 0, (c & 2) ? level.dims.y - 1 : 0,
                  (c & 4) ? level.dims.z - 1 : 0);
    const dvec3 u = lf.toIndex(lc.origin + lc.m * q);
    overLo = glm::max(overLo, -u);
    overHi = glm::max(overHi, u - fd);
  }
  const double tiny = 1e-9;
  const dvec3 lateral = 2.0 * std::max(0.0, reachMm) * lf.perMm;
  std::unique_ptr<DenseBits> dense;
  KeySet sparse;
  if (out.totalBricks() <= kDenseLimit) dense = std::make_unique<DenseBits>(out.totalBricks());
  for (std::uint64_t key : fine.keys()) {
    const glm::ivec3 b = fine.brick(key);
    // Samples reading a voxel of b lie in [L, U + 1] ∩ [0, d - 1].
    dvec3 lo, hi;
    bool overhangs = false;
    for (int a = 0; a < 3; ++a) {
      const int L = b[a] * fine.brickSize(), U = std::min(L + fine.brickSize(), fine.dims()[a]) - 1;
      lo[a] = double(L);
      hi[a] = std::min(double(U + 1), fd[a]);
      if (L == 0 && overLo[a] > tiny) {
        lo[a] -= overLo[a];
        overhangs = true;
      }
      if (U == fine.dims()[a] - 1 && overHi[a] > tiny) {
        hi[a] += overHi[a];
        overhangs = true;
      }
    }
    if (overhangs) {
      lo -= lateral;
      hi += lateral;
    }
    dvec3 uLo(std::numeric_limits<double>::infinity()), uHi(-uLo);
    for (int c = 0; c < 8; ++c) {
      const dvec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
      const dvec3 u = T * p + t0;
      uLo = glm::min(uLo, u);
      uHi = glm::max(uHi, u);
    }
    glm::ivec3 c0, c1;
    bool any = true;
    for (int a = 0; a < 3 && any; ++a)
      any = brickRange(uLo[a], uHi[a], level.dims[a], brickSize, apron, slack, c0[a], c1[a]);
    if (!any) continue;
    for (int z = c0.z; z <= c1.z; ++z)
      for (int y = c0.y; y <= c1.y; ++y)
        for (int x = c0.x; x <= c1.x; ++x) {
          const std::uint64_t k = out.key({x, y, z});
          if (dense)
            dense->mark(k);
          else
            sparse.mark(k);
        }
  }
  std::vector<std::uint64_t> keys;
  if (dense)
    keys = dense->keys();
  else
    sparse.appendTo(keys);
  return BrickSet::fromKeys(level.dims, brickSize, std::move(keys));
}

}  // namespace thinvol
