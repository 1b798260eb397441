#include "PhantomCommon.hpp"

#include "scene/Camera.hpp"
#include "scene/Shell.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

// stb_easy_font defines all its functions static; the ones we do not call
// would trip -Wunused-function.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

namespace thinvol::phantom {

namespace {

double overlap(double a0, double a1, double b0, double b1) {
  return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
}

}  // namespace

double InkMask::Ellipse::implicit(glm::dvec2 p) const {
  glm::dvec2 d = p - centre;
  glm::dvec2 q(c * d.x + s * d.y, -s * d.x + c * d.y);
  return (q.x * q.x) / (semiAxes.x * semiAxes.x) + (q.y * q.y) / (semiAxes.y * semiAxes.y);
}

InkMask::InkMask(const Rect2& domain, double texel, double blur)
    : domain_(domain), texel_(texel), blur_(blur) {
  CHECK(texel > 0.0 && blur > 0.0);
  glm::dvec2 size = domain.hi - domain.lo;
  CHECK(size.x > 0.0 && size.y > 0.0);
  nx_ = int(std::ceil(size.x / texel));
  ny_ = int(std::ceil(size.y / texel));
  raster_.assign(std::size_t(nx_) * ny_, 0.0f);
}

void InkMask::addRect(const Rect2& r) {
  rects_.push_back(r);
  // Exact box-filter coverage of an axis-aligned rectangle: the product of
  // the two 1-D overlaps, summed over rectangles (stb's quads abut at glyph
  // joints, where a sum keeps the coverage seamless).
  double h = 0.5 * blur_, area = blur_ * blur_;
  int i0 = std::max(0, int(std::floor((r.lo.x - h - domain_.lo.x) / texel_)));
  int i1 = std::min(nx_ - 1, int(std::ceil((r.hi.x + h - domain_.lo.x) / texel_)));
  int j0 = std::max(0, int(std::floor((r.lo.y - h - domain_.lo.y) / texel_)));
  int j1 = std::min(ny_ - 1, int(std::ceil((r.hi.y + h - domain_.lo.y) / texel_)));
  for (int j = j0; j <= j1; ++j) {
    double cy = domain_.lo.y + (j + 0.5) * texel_;
    double oy = overlap(cy - h, cy + h, r.lo.y, r.hi.y);
    if (oy <= 0.0) continue;
    for (int i = i0; i <= i1; ++i) {
      double cx = domain_.lo.x + (i + 0.5) * texel_;
      double ox = overlap(cx - h, cx + h, r.lo.x, r.hi.x);
      raster_[std::size_t(j) * nx_ + i] += float(ox * oy / area);
    }
  }
}

void InkMask::addEllipse(glm::dvec2 centre, glm::dvec2 semiAxes, double angle) {
  CHECK(semiAxes.x > 0.0 && semiAxes.y > 0.0);
  Ellipse e{centre, semiAxes, std::cos(angle), std::sin(angle)};
  ellipses_.push_back(e);
  // Coverage from the first-order distance to the boundary, f / |grad f| with
  // f = sqrt(k) - 1: a one-voxel linear ramp centred on the exact boundary.
  double reach = std::max(semiAxes.x, semiAxes.y) + blur_;
  int i0 = std::max(0, int(std::floor((centre.x - reach - domain_.lo.x) / texel_)));
  int i1 = std::min(nx_ - 1, int(std::ceil((centre.x + reach - domain_.lo.x) / texel_)));
  int j0 = std::max(0, int(std::floor((centre.y - reach - domain_.lo.y) / texel_)));
  int j1 = std::min(ny_ - 1, int(std::ceil((centre.y + reach - domain_.lo.y) / texel_)));
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      glm::dvec2 p = domain_.lo + (glm::dvec2(i, j) + 0.5) * texel_;
      glm::dvec2 d = p - centre;
      glm::dvec2 q(e.c * d.x + e.s * d.y, -e.s * d.x + e.c * d.y);
      double k = std::sqrt(e.implicit(p));
      double cov = 1.0;
      if (k > 1e-9) {
        glm::dvec2 g(q.x / (semiAxes.x * semiAxes.x), q.y / (semiAxes.y * semiAxes.y));
        double dist = (k - 1.0) / (glm::length(g) / k);
        cov = clamp01(0.5 - dist / blur_);
      }
      raster_[std::size_t(j) * nx_ + i] += float(cov);
    }
  }
}

Rect2 InkMask::addText(const std::vector<std::string>& lines, double scale, double lineGap,
                       glm::dvec2 centre) {
  constexpr double kCapHeight = 7.0;  // stb_easy_font capitals span y in [0, 7]
  double blockHeight = double(lines.size()) * kCapHeight + double(lines.size() - 1) * lineGap;
  Rect2 extent{glm::dvec2(1e300), glm::dvec2(-1e300)};
  std::vector<char> buffer(1 << 18);
  for (std::size_t l = 0; l < lines.size(); ++l) {
    std::vector<char> text(lines[l].begin(), lines[l].end());
    text.push_back('\0');
    double top = double(l) * (kCapHeight + lineGap);
    int quads = stb_easy_font_print(0.0f, float(top), text.data(), nullptr, buffer.data(),
                                    int(buffer.size()));
    CHECK(quads > 0);
    // stb's vertex: x, y, z (float) and 4 colour bytes; x right, y down.
    auto vertex = [&](int q, int c) {
      const float* f = reinterpret_cast<const float*>(buffer.data() + (q * 4 + c) * 16);
      return glm::dvec2(f[0], f[1]);
    };
    double xmin = 1e300, xmax = -1e300;
    for (int q = 0; q < quads; ++q) {
      xmin = std::min(xmin, vertex(q, 0).x);
      xmax = std::max(xmax, vertex(q, 2).x);
    }
    double xmid = 0.5 * (xmin + xmax);
    for (int q = 0; q < quads; ++q) {
      glm::dvec2 a = vertex(q, 0), b = vertex(q, 2);  // top-left, bottom-right
      // Font y grows downwards, v upwards: v = centre.y + (H/2 - y) * scale.
      Rect2 r{
          glm::dvec2(centre.x + (a.x - xmid) * scale, centre.y + (0.5 * blockHeight - b.y) * scale),
          glm::dvec2(centre.x + (b.x - xmid) * scale,
                     centre.y + (0.5 * blockHeight - a.y) * scale)};
      CHECK_MSG(r.lo.x >= domain_.lo.x && r.hi.x <= domain_.hi.x && r.lo.y >= domain_.lo.y &&
                    r.hi.y <= domain_.hi.y,
                "text does not fit the sheet: " + lines[l]);
      addRect(r);
      extent.lo = glm::min(extent.lo, r.lo);
      extent.hi = glm::max(extent.hi, r.hi);
    }
  }
  return extent;
}

double InkMask::coverage(glm::dvec2 p) const {
  // Bilinear between texel centres, clamped at the raster's edges.
  double fx = (p.x - domain_.lo.x) / texel_ - 0.5, fy = (p.y - domain_.lo.y) / texel_ - 0.5;
  fx = std::clamp(fx, 0.0, double(nx_ - 1));
  fy = std::clamp(fy, 0.0, double(ny_ - 1));
  int i0 = std::min(int(fx), nx_ - 2 < 0 ? 0 : nx_ - 2);
  int j0 = std::min(int(fy), ny_ - 2 < 0 ? 0 : ny_ - 2);
  int i1 = std::min(i0 + 1, nx_ - 1), j1 = std::min(j0 + 1, ny_ - 1);
  double tx = fx - i0, ty = fy - j0;
  auto at = [&](int i, int j) { return std::min(1.0, double(raster_[std::size_t(j) * nx_ + i])); };
  double a = at(i0, j0) + tx * (at(i1, j0) - at(i0, j0));
  double b = at(i0, j1) + tx * (at(i1, j1) - at(i0, j1));
  return a + ty * (b - a);
}

bool InkMask::inside(glm::dvec2 p) const {
  if (!domain_.contains(p)) return false;
  for (const Rect2& r : rects_)
    if (r.contains(p)) return true;
  for (const Ellipse& e : ellipses_)
    if (e.implicit(p) < 1.0) return true;
  return false;
}

ImageGray8 InkMask::truth(glm::dvec2 lo, glm::dvec2 hi, int width, int height) const {
  CHECK(width > 0 && height > 0);
  ImageGray8 img(width, height);
  double pw = (hi.x - lo.x) / width, ph = (hi.y - lo.y) / height;
  for (int j = 0; j < height; ++j) {
    double y = hi.y - (j + 0.5) * ph;
    for (int i = 0; i < width; ++i) {
      double x = lo.x + (i + 0.5) * pw;
      // Only look at shapes near the pixel: the coarse raster says where.
      if (coverage({x, y}) <= 0.0) continue;
      img.at(i, j) = inside({x, y}) ? 255 : 0;
    }
  }
  return img;
}

std::uint64_t hash64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::vector<double> uniformSamples(double a, double b, double maxStep) {
  CHECK(b > a && maxStep > 0.0);
  int n = std::max(1, int(std::ceil((b - a) / maxStep)));
  std::vector<double> s(std::size_t(n) + 1);
  for (int i = 0; i <= n; ++i) s[std::size_t(i)] = a + (b - a) * double(i) / n;
  s.back() = b;
  return s;
}

MeshPair gridMesh(const std::vector<double>& us, const std::vector<double>& vs,
                  const std::function<glm::dvec3(double u, double v)>& surface) {
  CHECK(us.size() >= 2 && vs.size() >= 2);
  MeshPair m;
  std::size_t nu = us.size(), nv = vs.size();
  m.flat.reserve(nu * nv);
  m.curved.reserve(nu * nv);
  for (double v : vs) {
    for (double u : us) {
      m.flat.emplace_back(u, v, 0.0);
      m.curved.push_back(surface(u, v));
    }
  }
  m.faces.reserve(2 * (nu - 1) * (nv - 1));
  for (std::size_t j = 0; j + 1 < nv; ++j) {
    for (std::size_t i = 0; i + 1 < nu; ++i) {
      auto id = [&](std::size_t a, std::size_t b) { return std::uint32_t(b * nu + a); };
      // (u, v) -> (u+1, v) -> (u+1, v+1) turns left: CCW seen from +z.
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

void fillVolume(Volume& volume, const std::function<double(const glm::dvec3&)>& value, double noise,
                std::uint64_t seed) {
  CHECK(volume.type() == VoxelType::U8);
  glm::ivec3 d = volume.dims();
  std::byte* out = volume.bytes().data();
  auto slices = [&](int first, int stride) {
    for (int k = first; k < d.z; k += stride) {
      for (int j = 0; j < d.y; ++j) {
        for (int i = 0; i < d.x; ++i) {
          std::size_t li = volume.linearIndex(i, j, k);
          double v = value(volume.indexToPhysical(glm::dvec3(i, j, k)));
          v += noise * hash01(seed ^ (std::uint64_t(li) * 0x2545f4914f6cdd1dull));
          out[li] = std::byte(std::uint8_t(std::clamp(std::lround(v), 0L, 255L)));
        }
      }
    }
  };
  int threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(slices, t, threads);
  slices(0, threads);
  for (std::thread& t : pool) t.join();
}

PhantomMeta inkSheetMeta(const SheetMaterial& mat, double noise) {
  PhantomMeta meta;
  meta.sheetThickness = mat.thickness;
  meta.inkThickness = mat.inkThickness;
  // The thin view samples from p + front n to p - back n (spec §2): one ramp
  // past the ink layer in front, one past the body behind. Neighbouring
  // windings / layers are kept much farther away than this.
  meta.front = 0.5 * mat.thickness + mat.inkThickness + mat.ramp;
  meta.back = 0.5 * mat.thickness + mat.ramp;
  // At a stroke's edge the ink coverage is 1/2, i.e. the value inkValue / 2
  // over the empty space in front of the sheet. Centring a steep window (and
  // the iso value) there puts the Otsu threshold of the rendered thin view on
  // the exact boundary of truth.png, while the body stays below the window.
  meta.iso = 0.5 * mat.inkValue;
  meta.tfMin = meta.iso - 10.0;
  meta.tfMax = meta.iso + 10.0;
  CHECK(meta.tfMin > mat.bodyValue + noise);
  meta.mode = RenderMode::Dvr;
  return meta;
}

Phantom finishPhantom(std::string name, Volume volume, MeshPair mesh, const InkMask& ink,
                      PhantomMeta meta) {
  std::vector<std::string> warnings;
  Result<void> valid = validateMeshPair(mesh, name + "/curved.obj", name + "/flat.obj", &warnings);
  // Our meshes are built to spec §2; a warning (rotation, mirroring) would mean
  // the construction is wrong and the truth no longer matches.
  CHECK_MSG(valid.ok(), valid.ok() ? std::string() : valid.error().message());
  CHECK_MSG(warnings.empty(), warnings.empty() ? std::string() : warnings.front());

  glm::dvec3 lo, hi;
  boundingBox(mesh.flat, lo, hi);
  // The truth is framed exactly as the `--fit` view is.
  int height = Camera::fitHeight(lo, hi, meta.fitWidth);
  Phantom ph;
  ph.name = std::move(name);
  ph.truth = ink.truth(glm::dvec2(lo), glm::dvec2(hi), meta.fitWidth, height);
  volume.updateStatistics();
  ph.volume = std::move(volume);
  ph.mesh = std::move(mesh);
  ph.meta = std::move(meta);
  return ph;
}

}  // namespace thinvol::phantom
