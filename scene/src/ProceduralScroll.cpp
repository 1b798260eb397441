// ProceduralScroll: the voxel function, its per-chunk evaluation (a 2-D
// table of the sheet coordinates per chunk column, then vectorisable loops
// over the chunk's slices) and the chunk bound that answers air for free.
#include "scene/ProceduralScroll.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <numbers>
#include <thread>

#include "PhantomSpiral.hpp"
#include "ProceduralScrollText.hpp"
#include "scene/Check.hpp"

namespace thinvol {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Coverage of [lo, hi] by a box filter of width R centred at x: the exact
// 1-D box-filtered indicator (its mass is hi - lo whatever R).
inline double cover(double x, double lo, double hi, double R) {
  double c = (std::min(x + 0.5 * R, hi) - std::max(x - 0.5 * R, lo)) / R;
  return c < 0.0 ? 0.0 : (c > 1.0 ? 1.0 : c);
}

// 32-bit integer hash (murmur3's finaliser): vectorises (32-bit multiplies).
inline std::uint32_t mix32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x85ebca6bu;
  x ^= x >> 13;
  x *= 0xc2b2ae35u;
  x ^= x >> 16;
  return x;
}
inline std::uint32_t columnHash(int i, int j) {
  return std::uint32_t(i) * 0x9e3779b1u ^ std::uint32_t(j) * 0x85ebca77u;
}
inline std::uint32_t sliceHash(int k, int level, std::uint32_t seed) {
  return std::uint32_t(k) * 0xc2b2ae3du ^ std::uint32_t(level) * 0x27d4eb2fu ^ seed;
}
inline float unitOf(std::uint32_t h) {
  return float(std::int32_t(h >> 8)) * 0x1.0p-24f;
}

inline std::uint16_t toU16(float v) {
  v = std::min(std::max(v + 0.5f, 0.0f), 65535.0f);
  return std::uint16_t(std::int32_t(v));
}

}  // namespace

// Per-column sheet state (one (x, y) column of a level): everything but z.
struct Column {
  float body = 0.0f;    // bodyValue · body coverage · edge_u
  float ink = 0.0f;     // inkValue · ink-layer coverage · edge_u
  float active = 0.0f;  // coverage of sheet and ink together (weights the noise)
  double u = 0.0;       // arc length (mm)
};

struct ProceduralScroll::Impl {
  ProceduralScrollParams p;
  phantom::ArchimedeanSpiral spiral;
  double a, b, theta1, length;
  glm::dvec2 axis;  // physical x, y of the roll's axis
  ScrollText text;

  explicit Impl(const ProceduralScrollParams& params)
      : p(params),
        spiral(params.innerRadius, params.windingGap / kTwoPi, 0.0, kTwoPi * params.windings),
        a(params.innerRadius),
        b(params.windingGap / kTwoPi),
        theta1(kTwoPi * params.windings),
        length(spiral.length()),
        axis(0.5 * glm::dvec2(params.fullDims.x - 1, params.fullDims.y - 1) * params.spacing) {}

  double reachW(double R) const { return 0.5 * p.thickness + p.inkThickness + 0.5 * R; }
  // |ρ - r| = |w| / cos α; cos α >= r / sqrt(r² + b²) with r >= a / 2.
  double radialReach(double R) const {
    return reachW(R) * std::sqrt(1.0 + 4.0 * b * b / (a * a)) + 1e-6;
  }
  double thetaSlack(double R) const { return 2.0 * R / a + 1e-9; }

  Column column(double px, double py, double R) const {
    Column c;
    const double dx = px - axis.x, dy = py - axis.y;
    const double rho = std::hypot(dx, dy), phi = std::atan2(dy, dx);
    const double k = std::round(((rho - a) / b - phi) / kTwoPi);
    const double theta = phi + kTwoPi * k;
    const double slack = thetaSlack(R);
    if (theta < -slack || theta > theta1 + slack) return c;
    const double r = a + b * theta;
    const double w = (rho - r) * r / std::sqrt(r * r + b * b);
    if (std::abs(w) >= reachW(R)) return c;
    c.u = spiral.arcLength(theta);
    const double edgeU = cover(c.u, 0.0, length, R);
    const double h = 0.5 * p.thickness;
    c.body = float(p.bodyValue * cover(w, -h, h, R) * edgeU);
    c.ink = float(p.inkValue * cover(w, h, h + p.inkThickness, R) * edgeU);
    // The noise lives in the sheet and its ink: weighted by their coverage,
    // so a coarse voxel's noise mass is the fine voxels' (and air stays 0).
    c.active = float(cover(w, -h, h + p.inkThickness, R) * edgeU);
    return c;
  }
  float edgeZ(double z, double R) const { return float(cover(z, p.zLo, p.zHi, R)); }
  ScrollText::Span textSpanU(double u, double R) const {
    return text.spanX(u / p.fontUnit, R / p.fontUnit);
  }
  ScrollText::Span textSpanZ(double z, double R) const {
    return text.spanY((p.zHi - z) / p.fontUnit, R / p.fontUnit);
  }
  double textCoverage(const ScrollText::Span& su, const ScrollText::Span& sz, double R) const {
    return text.coverage(su, sz, R / p.fontUnit);
  }
  // Noise of mean noise / 2 at every level, its spread shrinking like a mean of 8^l samples.
  float noiseAmp(int level) const { return float(p.noise / std::pow(2.0, 1.5 * level)); }
  float noiseMean() const { return float(0.5 * p.noise); }
};

ProceduralScrollParams ProceduralScrollParams::huge() {
  return ProceduralScrollParams{};
}

ProceduralScrollParams ProceduralScrollParams::scaledTo(int side) {
  CHECK(side >= 16);
  ProceduralScrollParams p;
  p.fullDims = glm::ivec3(side);
  p.spacing = 80.0 / side;
  p.thickness = std::max(p.thickness, 3.0 * p.spacing);
  p.inkThickness = std::max(p.inkThickness, 2.0 * p.spacing);
  p.fontUnit = std::max(p.fontUnit, 1.5 * p.spacing);
  return p;
}

ProceduralScroll::ProceduralScroll(const ProceduralScrollParams& params)
    : params_(params), impl_(std::make_unique<Impl>(params)) {
  ProceduralScrollParams& p = params_;
  if (p.dims == glm::ivec3(0)) p.dims = p.fullDims - p.cropLo;
  CHECK(glm::all(glm::greaterThanEqual(p.cropLo, glm::ivec3(0))) &&
        glm::all(glm::greaterThan(p.dims, glm::ivec3(0))) &&
        glm::all(glm::lessThanEqual(p.cropLo + p.dims, p.fullDims)));
  CHECK(p.spacing > 0.0 && p.chunk > 0 && p.windingGap > 0.0 && p.innerRadius > 0.0);
  impl_->p = p;
  name_ = "procedural scroll " + std::to_string(p.dims.x) + "x" + std::to_string(p.dims.y) + "x" +
          std::to_string(p.dims.z);
  format_ = "procedural";
  type_ = VoxelType::U16;
  fill_ = 0.0;
  SourceLevel l;
  l.dims = p.dims;
  l.spacing = glm::dvec3(p.spacing);
  l.origin = glm::dvec3(p.cropLo) * p.spacing;
  for (;;) {
    l.chunk = glm::min(glm::ivec3(p.chunk), l.dims);
    levels_.push_back(l);
    if (std::max({l.dims.x, l.dims.y, l.dims.z}) <= 128) break;
    // Halve every axis longer than one voxel (rounding up); the coarse
    // voxel's centre is the mean of its two fine ones.
    for (int i = 0; i < 3; ++i)
      if (l.dims[i] > 1) {
        l.origin[i] += 0.5 * l.spacing[i];
        l.spacing[i] *= 2.0;
        l.dims[i] = (l.dims[i] + 1) / 2;
      }
  }
}

ProceduralScroll::~ProceduralScroll() = default;

std::unique_ptr<ProceduralScroll> makeProceduralScroll(const ProceduralScrollParams& params) {
  return std::make_unique<ProceduralScroll>(params);
}

bool ProceduralScroll::chunkMayHoldSheet(int levelIndex, glm::ivec3 chunk) const {
  const SourceLevel& l = level(levelIndex);
  const Impl& m = *impl_;
  const double R = l.spacing.x;
  const glm::ivec3 lo = chunk * l.chunk, hi = glm::min(lo + l.chunk, l.dims) - 1;
  const glm::dvec3 plo = l.origin + l.spacing * glm::dvec3(lo);
  const glm::dvec3 phi = l.origin + l.spacing * glm::dvec3(hi);
  if (phi.z <= m.p.zLo - 0.5 * R || plo.z >= m.p.zHi + 0.5 * R) return false;
  const double x0 = plo.x - m.axis.x, x1 = phi.x - m.axis.x;
  const double y0 = plo.y - m.axis.y, y1 = phi.y - m.axis.y;
  const double rhoMin = std::hypot(std::clamp(0.0, x0, x1), std::clamp(0.0, y0, y1));
  const double rhoMax =
      std::max(std::hypot(x0, y0),
               std::max(std::hypot(x1, y0), std::max(std::hypot(x0, y1), std::hypot(x1, y1))));
  double phiA = -std::numbers::pi, phiB = std::numbers::pi;
  if (rhoMin > 1e-9) {
    // A box not holding the axis spans its corners' angles (< π).
    const double centre = std::atan2(0.5 * (y0 + y1), 0.5 * (x0 + x1));
    double dmin = 0.0, dmax = 0.0;
    const glm::dvec2 corners[] = {{x0, y0}, {x1, y0}, {x0, y1}, {x1, y1}};
    for (glm::dvec2 c : corners) {
      double d = std::remainder(std::atan2(c.y, c.x) - centre, kTwoPi);
      dmin = std::min(dmin, d);
      dmax = std::max(dmax, d);
    }
    phiA = centre + dmin - 1e-9;
    phiB = centre + dmax + 1e-9;
  }
  const double reach = m.radialReach(R), slack = m.thetaSlack(R);
  const double kLo = std::floor((-slack - phiB) / kTwoPi);
  const double kHi = std::ceil((m.theta1 + slack - phiA) / kTwoPi);
  for (double k = kLo; k <= kHi; k += 1.0) {
    const double tA = std::max(phiA + kTwoPi * k, -slack);
    const double tB = std::min(phiB + kTwoPi * k, m.theta1 + slack);
    if (tA > tB) continue;
    const double rA = m.a + m.b * tA, rB = m.a + m.b * tB;
    if (rB >= rhoMin - reach && rA <= rhoMax + reach) return true;
  }
  return false;
}

ChunkPresence ProceduralScroll::presence(int levelIndex, glm::ivec3 chunk) {
  return chunkMayHoldSheet(levelIndex, chunk) ? ChunkPresence::Unknown : ChunkPresence::Absent;
}

std::uint16_t ProceduralScroll::voxel(int levelIndex, glm::ivec3 v) const {
  const SourceLevel& l = level(levelIndex);
  CHECK(glm::all(glm::greaterThanEqual(v, glm::ivec3(0))) && glm::all(glm::lessThan(v, l.dims)));
  const Impl& m = *impl_;
  const double R = l.spacing.x;
  const glm::dvec3 pos = l.origin + l.spacing * glm::dvec3(v);
  const float ez = m.edgeZ(pos.z, R);
  if (ez <= 0.0f) return 0;
  const Column c = m.column(pos.x, pos.y, R);
  const float amp = m.noiseAmp(levelIndex), mean = m.noiseMean();
  const std::uint32_t hz = sliceHash(v.z, levelIndex, m.p.seed);
  float value =
      ez * (c.body + c.active * (mean + amp * (unitOf(mix32(columnHash(v.x, v.y) ^ hz)) - 0.5f)));
  if (c.ink > 0.0f)
    value += ez * (c.ink * float(m.textCoverage(m.textSpanU(c.u, R), m.textSpanZ(pos.z, R), R)));
  return toU16(value);
}

namespace {

// The inner loops, also built for AVX2 and picked at load time (the
// project builds for baseline x86-64). Without FMA contraction either clone
// computes the same floats as voxel().
__attribute__((target_clones("avx2", "default"))) void bodyAndNoise(
    float* v, const float* body, const float* active, const std::uint32_t* hashes, std::size_t n,
    float ez, float mean, float amp, std::uint32_t hz) {
  for (std::size_t c = 0; c < n; ++c)
    v[c] = ez * (body[c] + active[c] * (mean + amp * (unitOf(mix32(hashes[c] ^ hz)) - 0.5f)));
}

__attribute__((target_clones("avx2", "default"))) void toU16Row(std::uint16_t* dst,
                                                                const float* src, std::size_t n) {
  for (std::size_t x = 0; x < n; ++x) dst[x] = toU16(src[x]);
}

// One chunk: the column table, then slice by slice a vectorisable pass for
// body and noise and a pass over the inked columns. nullopt when every
// voxel is air.
ChunkData computeChunk(const ProceduralScroll::Impl& m, const SourceLevel& l, int levelIndex,
                       glm::ivec3 chunk) {
  const double R = l.spacing.x;
  const glm::ivec3 lo = chunk * l.chunk, hi = glm::min(lo + l.chunk, l.dims);
  const glm::ivec3 n = hi - lo;
  const std::size_t columns = std::size_t(n.x) * n.y;
  std::vector<float> body(columns), active(columns);
  std::vector<std::uint32_t> hashes(columns);
  std::vector<std::uint32_t> inked;  // column indices with ink
  std::vector<float> inkValue;
  std::vector<ScrollText::Span> inkU;
  bool any = false;
  for (int y = 0; y < n.y; ++y)
    for (int x = 0; x < n.x; ++x) {
      const std::size_t c = std::size_t(y) * n.x + x;
      const glm::dvec2 p =
          glm::dvec2(l.origin) + glm::dvec2(l.spacing) * glm::dvec2(lo.x + x, lo.y + y);
      const Column col = m.column(p.x, p.y, R);
      body[c] = col.body;
      active[c] = col.active;
      hashes[c] = columnHash(lo.x + x, lo.y + y);
      if (col.ink > 0.0f) {
        inked.push_back(std::uint32_t(c));
        inkValue.push_back(col.ink);
        inkU.push_back(m.textSpanU(col.u, R));
      }
      any = any || col.active > 0.0f;
    }
  if (!any) return std::nullopt;
  const float amp = m.noiseAmp(levelIndex), mean = m.noiseMean();
  std::vector<std::byte> bytes(l.chunkVoxels() * sizeof(std::uint16_t));
  std::vector<float> row(columns);
  bool anySlice = false;
  for (int z = 0; z < n.z; ++z) {
    const double pz = l.origin.z + l.spacing.z * (lo.z + z);
    const float ez = m.edgeZ(pz, R);
    if (ez <= 0.0f) continue;  // the chunk's bytes are zero already
    anySlice = true;
    const std::uint32_t hz = sliceHash(lo.z + z, levelIndex, m.p.seed);
    float* v = row.data();
    bodyAndNoise(v, body.data(), active.data(), hashes.data(), columns, ez, mean, amp, hz);
    const ScrollText::Span sz = m.textSpanZ(pz, R);
    for (std::size_t q = 0; q < inked.size(); ++q)
      v[inked[q]] += ez * (inkValue[q] * float(m.textCoverage(inkU[q], sz, R)));
    // Rows of the chunk's full shape (x fastest); voxels beyond dims stay 0.
    auto* out =
        reinterpret_cast<std::uint16_t*>(bytes.data()) + std::size_t(z) * l.chunk.y * l.chunk.x;
    for (int y = 0; y < n.y; ++y)
      toU16Row(out + std::size_t(y) * l.chunk.x, v + std::size_t(y) * n.x, std::size_t(n.x));
  }
  if (!anySlice) return std::nullopt;
  return bytes;
}

}  // namespace

std::vector<Result<ChunkData>> ProceduralScroll::readChunks(int levelIndex,
                                                            std::span<const glm::ivec3> chunks) {
  const SourceLevel& l = level(levelIndex);
  for (glm::ivec3 c : chunks)
    CHECK(glm::all(glm::greaterThanEqual(c, glm::ivec3(0))) &&
          glm::all(glm::lessThan(c, l.chunkCount())));
  std::vector<ChunkData> data(chunks.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < chunks.size();)
      if (chunkMayHoldSheet(levelIndex, chunks[i]))
        data[i] = computeChunk(*impl_, l, levelIndex, chunks[i]);
  };
  int threads = params_.threads > 0 ? params_.threads
                                    : int(std::max(1u, std::thread::hardware_concurrency()));
  threads = int(std::min<std::size_t>(std::size_t(threads), chunks.size()));
  if (threads <= 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
  }
  std::vector<Result<ChunkData>> out;
  out.reserve(chunks.size());
  for (auto& d : data) out.emplace_back(std::move(d));
  return out;
}

MeshPair ProceduralScroll::segmentMesh(const ScrollSegment& s) const {
  CHECK(s.verticesU >= 2 && s.verticesV >= 2 && s.arcLength > 0.0 && s.height > 0.0);
  const Impl& m = *impl_;
  const double uc = m.spiral.arcLength(s.centreAngle + kTwoPi * s.winding);
  const double u0 = uc - 0.5 * s.arcLength, z0 = s.zCentre - 0.5 * s.height;
  const std::size_t nu = std::size_t(s.verticesU), nv = std::size_t(s.verticesV);
  std::vector<glm::dvec2> ring(nu);
  for (std::size_t i = 0; i < nu; ++i) {
    double theta = m.spiral.thetaAtArcLength(u0 + s.arcLength * double(i) / double(nu - 1));
    ring[i] = m.axis + m.spiral.point(theta);
  }
  MeshPair mesh;
  mesh.curved.reserve(nu * nv);
  mesh.flat.reserve(nu * nv);
  for (std::size_t j = 0; j < nv; ++j) {
    const double v = s.height * double(j) / double(nv - 1);
    for (std::size_t i = 0; i < nu; ++i) {
      mesh.flat.emplace_back(s.arcLength * double(i) / double(nu - 1), v, 0.0);
      mesh.curved.emplace_back(ring[i], z0 + v);
    }
  }
  // Each cell (u, v) -> (u+1, v) -> (u+1, v+1) turns left: CCW seen from +z;
  // M_curv's normal ∂S/∂u × ∂S/∂z points outwards.
  mesh.faces.reserve(2 * (nu - 1) * (nv - 1));
  auto id = [&](std::size_t i, std::size_t j) { return std::uint32_t(j * nu + i); };
  for (std::size_t j = 0; j + 1 < nv; ++j)
    for (std::size_t i = 0; i + 1 < nu; ++i) {
      mesh.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return mesh;
}

void ProceduralScroll::segmentBounds(const ScrollSegment& s, glm::dvec3& lo, glm::dvec3& hi) const {
  const Impl& m = *impl_;
  const double uc = m.spiral.arcLength(s.centreAngle + kTwoPi * s.winding);
  lo = glm::dvec3(1e300);
  hi = glm::dvec3(-1e300);
  const int n = std::max(s.verticesU, 64);
  for (int i = 0; i < n; ++i) {
    double u = uc + s.arcLength * (double(i) / double(n - 1) - 0.5);
    glm::dvec2 p = m.axis + m.spiral.point(m.spiral.thetaAtArcLength(u));
    lo = glm::min(lo, glm::dvec3(p, s.zCentre - 0.5 * s.height));
    hi = glm::max(hi, glm::dvec3(p, s.zCentre + 0.5 * s.height));
  }
}

glm::ivec3 ProceduralScroll::cropAround(const ScrollSegment& s, glm::ivec3 dims) const {
  glm::dvec3 lo, hi;
  segmentBounds(s, lo, hi);
  const glm::dvec3 centre = 0.5 * (lo + hi) / params_.spacing;
  glm::ivec3 c = glm::ivec3(glm::round(centre - 0.5 * glm::dvec3(dims)));
  return glm::clamp(c, glm::ivec3(0), glm::max(params_.fullDims - dims, glm::ivec3(0)));
}

}  // namespace thinvol
