// Phantoms (spec §6): deterministic, meshes to spec §2, truth consistent with
// the volume, and the thin view of each phantom reproducing its truth mask.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <utility>

#include <nlohmann/json.hpp>

#include "scene/Camera.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/Phantoms.hpp"
#include "scene/Shell.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol {
namespace {

// Each phantom is built once per test binary (they take a moment each).
const Phantom& cached(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Phantom>> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    Result<Phantom> r = makePhantom(name);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message());
    it = cache.emplace(name, std::make_unique<Phantom>(std::move(r).value())).first;
  }
  return *it->second;
}

std::filesystem::path outputDir() {
  const char* env = std::getenv("THINVOL_TEST_OUTPUT_DIR");
  std::filesystem::path dir = env ? env : std::filesystem::temp_directory_path() / "thinvol-tests";
  std::filesystem::create_directories(dir);
  return dir;
}

void flatBounds(const MeshPair& m, glm::dvec3& lo, glm::dvec3& hi) {
  lo = glm::dvec3(1e300);
  hi = glm::dvec3(-1e300);
  for (const glm::dvec3& p : m.flat) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
}

// Angle-weighted vertex normals of M_curv (spec §2), computed here without
// the library so that the phantom checks stand on their own.
std::vector<glm::dvec3> normalsOf(const MeshPair& m) {
  std::vector<glm::dvec3> n(m.curved.size(), glm::dvec3(0.0));
  for (const Face& f : m.faces) {
    glm::dvec3 fn = glm::cross(m.curved[f[1]] - m.curved[f[0]], m.curved[f[2]] - m.curved[f[0]]);
    double len = glm::length(fn);
    if (len <= 0.0) continue;
    for (int c = 0; c < 3; ++c) {
      glm::dvec3 a = m.curved[f[(c + 1) % 3]] - m.curved[f[c]];
      glm::dvec3 b = m.curved[f[(c + 2) % 3]] - m.curved[f[c]];
      double angle =
          std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0));
      n[f[c]] += angle * fn / len;
    }
  }
  for (glm::dvec3& v : n) v = glm::normalize(v);
  return n;
}

// The truth pixel under a flat point (the `--fit` framing of spec §3).
bool truthAt(const Phantom& ph, const glm::dvec3& flat) {
  glm::dvec3 lo, hi;
  flatBounds(ph.mesh, lo, hi);
  int i = int(std::floor((flat.x - lo.x) / (hi.x - lo.x) * ph.truth.width));
  int j = int(std::floor((hi.y - flat.y) / (hi.y - lo.y) * ph.truth.height));
  if (i < 0 || j < 0 || i >= ph.truth.width || j >= ph.truth.height) return false;
  return ph.truth.at(i, j) > 127;
}

double fraction(const ImageGray8& m) {
  return double(std::count_if(m.pixels.begin(), m.pixels.end(), [](auto p) { return p > 127; })) /
         double(m.pixels.size());
}

class PhantomEach : public ::testing::TestWithParam<std::string> {};

INSTANTIATE_TEST_SUITE_P(Phantom, PhantomEach,
                         ::testing::Values("scroll", "papyrus", "dome", "battery"),
                         [](const auto& info) { return info.param; });

}  // namespace

TEST(Phantom, NamesAndUnknownName) {
  EXPECT_EQ(phantomNames(), (std::vector<std::string>{"scroll", "papyrus", "dome", "battery"}));
  Result<Phantom> r = makePhantom("teapot");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::BadInput);
  EXPECT_EQ(r.error().message(), "teapot: unknown phantom; known: scroll, papyrus, dome, battery");
}

TEST_P(PhantomEach, BuildsFastAndDeterministically) {
  auto t0 = std::chrono::steady_clock::now();
  Result<Phantom> again = makePhantom(GetParam());
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(again.ok());
  RecordProperty("build_seconds", std::to_string(seconds));
  std::cout << GetParam() << ": built in " << seconds << " s\n";
  // Generous bound: the target is < 2 s in Release on one core; debug and
  // sanitizer builds are far slower.
  EXPECT_LT(seconds, 60.0);

  const Phantom& a = cached(GetParam());
  const Phantom& b = *again;
  EXPECT_EQ(a.name, GetParam());
  EXPECT_EQ(a.volume.dims(), b.volume.dims());
  EXPECT_TRUE(std::equal(a.volume.bytes().begin(), a.volume.bytes().end(), b.volume.bytes().begin(),
                         b.volume.bytes().end()));
  EXPECT_EQ(a.mesh.curved, b.mesh.curved);
  EXPECT_EQ(a.mesh.flat, b.mesh.flat);
  EXPECT_EQ(a.mesh.faces, b.mesh.faces);
  EXPECT_EQ(a.truth.pixels, b.truth.pixels);
}

TEST_P(PhantomEach, VolumeSizeAndValues) {
  const Phantom& ph = cached(GetParam());
  const Volume& v = ph.volume;
  EXPECT_EQ(v.type(), VoxelType::U8);
  EXPECT_LE(v.voxelCount(), std::size_t(160) * 160 * 96);
  auto [lo, hi] = v.valueRange();
  EXPECT_LE(lo, 10.0);   // background: 0 plus faint noise
  EXPECT_GE(hi, 220.0);  // ink / inclusions
  EXPECT_LE(hi, 255.0);
  // The suggested settings bracket the materials: body below the window and
  // the iso value, ink above.
  EXPECT_LT(ph.meta.tfMin, ph.meta.tfMax);
  EXPECT_GT(ph.meta.iso, 110.0);  // above the body (100-110, noise included)
  EXPECT_LT(ph.meta.iso, hi);
  EXPECT_GT(ph.meta.front, 0.0);
  EXPECT_GT(ph.meta.back, 0.0);
  EXPECT_FALSE(ph.meta.description.empty());
}

TEST_P(PhantomEach, MeshIsADiscAndFlatIsCcw) {
  const Phantom& ph = cached(GetParam());
  const MeshPair& m = ph.mesh;
  ASSERT_EQ(m.curved.size(), m.flat.size());
  EXPECT_GE(m.faces.size(), 5000u);
  EXPECT_LE(m.faces.size(), 30000u);
  for (const glm::dvec3& p : m.flat) ASSERT_EQ(p.z, 0.0);
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edgeUse;
  for (const Face& f : m.faces) {
    glm::dvec3 a = m.flat[f[0]], b = m.flat[f[1]], c = m.flat[f[2]];
    double area2 = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    ASSERT_GT(area2, 0.0) << "flat face not CCW from +z";
    for (int k = 0; k < 3; ++k) {
      std::uint32_t u = f[k], w = f[(k + 1) % 3];
      ++edgeUse[{std::min(u, w), std::max(u, w)}];
    }
  }
  // Euler characteristic 1, manifold, one boundary loop: an open disc.
  std::map<std::uint32_t, std::vector<std::uint32_t>> boundary;
  for (const auto& [e, n] : edgeUse) {
    ASSERT_LE(n, 2);
    if (n == 1) {
      boundary[e.first].push_back(e.second);
      boundary[e.second].push_back(e.first);
    }
  }
  EXPECT_EQ(long(m.curved.size()) - long(edgeUse.size()) + long(m.faces.size()), 1);
  ASSERT_FALSE(boundary.empty());
  std::size_t loopLength = 0;
  std::uint32_t start = boundary.begin()->first, prev = start, cur = boundary[start][0];
  for (loopLength = 1; cur != start && loopLength <= boundary.size(); ++loopLength) {
    ASSERT_EQ(boundary[cur].size(), 2u);
    std::uint32_t next = boundary[cur][0] == prev ? boundary[cur][1] : boundary[cur][0];
    prev = cur;
    cur = next;
  }
  EXPECT_EQ(loopLength, boundary.size()) << "the boundary is not one loop";
}

TEST_P(PhantomEach, FlatIsIsometricWhereTheSheetIsDevelopable) {
  const Phantom& ph = cached(GetParam());
  const MeshPair& m = ph.mesh;
  double worst = 0.0, flatSum = 0.0, curvedSum = 0.0;
  for (const Face& f : m.faces) {
    for (int k = 0; k < 3; ++k) {
      double lf = glm::length(m.flat[f[(k + 1) % 3]] - m.flat[f[k]]);
      double lc = glm::length(m.curved[f[(k + 1) % 3]] - m.curved[f[k]]);
      worst = std::max(worst, std::abs(lc - lf) / lf);
      flatSum += lf;
      curvedSum += lc;
    }
  }
  RecordProperty("worst_edge_ratio", std::to_string(worst));
  if (GetParam() == "dome") {
    // Azimuthal equidistant: radial lengths kept, circles stretched by
    // θ / sin θ <= 1.2 at θ = 0.99 rad; curved edges are never longer.
    EXPECT_GT(worst, 0.01);
    EXPECT_LT(worst, 0.2);
    EXPECT_LT(curvedSum, flatSum);
  } else {
    // Arc length against chords of ≤ 1.5 mm on radii ≥ 7 mm.
    EXPECT_LT(worst, 0.01);
    EXPECT_NEAR(curvedSum / flatSum, 1.0, 1e-3);
  }
}

// Scroll and battery: M_curv's first row lies exactly on an Archimedean
// spiral about the volume's centre, and flat u is its arc length, checked
// against Simpson integration of ds = sqrt(r² + b²) dφ.
TEST(Phantom, SpiralFlatIsExactArcLength) {
  for (const char* name : {"scroll", "battery"}) {
    SCOPED_TRACE(name);
    const Phantom& ph = cached(name);
    const MeshPair& m = ph.mesh;
    glm::dvec2 axis(ph.volume.center());
    std::vector<double> phi, r;
    for (std::size_t i = 0; i < m.flat.size() && m.flat[i].y == m.flat[0].y; ++i) {
      glm::dvec2 q = glm::dvec2(m.curved[i]) - axis;
      double a = std::atan2(q.y, q.x);
      if (!phi.empty()) a = phi.back() + std::remainder(a - phi.back(), 2.0 * std::numbers::pi);
      phi.push_back(a);
      r.push_back(glm::length(q));
    }
    ASSERT_GT(phi.size(), 100u);
    // Least-squares line r = alpha + beta φ.
    double n = double(phi.size()), sp = 0, sr = 0, spp = 0, spr = 0;
    for (std::size_t i = 0; i < phi.size(); ++i) {
      sp += phi[i], sr += r[i], spp += phi[i] * phi[i], spr += phi[i] * r[i];
    }
    double beta = (n * spr - sp * sr) / (n * spp - sp * sp), alpha = (sr - beta * sp) / n;
    EXPECT_GT(phi.back() - phi.front(), 2.0 * 2.0 * std::numbers::pi);  // several windings, CCW
    double worstFit = 0.0, worstArc = 0.0, s = 0.0;
    for (std::size_t i = 0; i < phi.size(); ++i) {
      worstFit = std::max(worstFit, std::abs(r[i] - (alpha + beta * phi[i])));
      if (i > 0) {
        const int k = 16;  // Simpson on [φ_{i-1}, φ_i]
        double h = (phi[i] - phi[i - 1]) / k, sum = 0.0;
        for (int j = 0; j <= k; ++j) {
          double rr = alpha + beta * (phi[i - 1] + j * h);
          sum += (j == 0 || j == k ? 1 : (j % 2 ? 4 : 2)) * std::sqrt(rr * rr + beta * beta);
        }
        s += sum * h / 3.0;
      }
      worstArc = std::max(worstArc, std::abs(s - (m.flat[i].x - m.flat[0].x)));
    }
    EXPECT_LT(worstFit, 1e-9);
    EXPECT_LT(worstArc, 1e-6) << "flat u is not the arc length";
  }
}

TEST_P(PhantomEach, TruthIsFramedOnFlatAndSensible) {
  const Phantom& ph = cached(GetParam());
  glm::dvec3 lo, hi;
  flatBounds(ph.mesh, lo, hi);
  EXPECT_EQ(ph.truth.width, ph.meta.fitWidth);
  EXPECT_EQ(ph.truth.height, Camera::fitHeight(lo, hi, ph.meta.fitWidth));
  double f = fraction(ph.truth);
  RecordProperty("ink_fraction", std::to_string(f));
  EXPECT_GT(f, 0.03);
  EXPECT_LT(f, 0.40);
  // Nothing at the frame's border: the marks stay inside the sheet.
  for (int i = 0; i < ph.truth.width; ++i) {
    EXPECT_EQ(ph.truth.at(i, 0), 0);
    EXPECT_EQ(ph.truth.at(i, ph.truth.height - 1), 0);
  }
}

// The ink lies on the side M_curv's normal points to (the front), and the
// sheet body around M_curv: sampled along the normals at vertices under ink
// and under none.
TEST_P(PhantomEach, NormalsPointToTheInk) {
  const Phantom& ph = cached(GetParam());
  const MeshPair& m = ph.mesh;
  std::vector<glm::dvec3> n = normalsOf(m);
  double h = ph.meta.sheetThickness, t = ph.meta.inkThickness;
  double frontInk = 0, backInk = 0, midInk = 0, frontPlain = 0, midPlain = 0;
  int nInk = 0, nPlain = 0;
  for (std::size_t i = 0; i < m.curved.size(); ++i) {
    const glm::dvec3& p = m.curved[i];
    double off = 0.5 * h + 0.5 * t;
    double f = ph.volume.samplePhysical(p + off * n[i]);
    double b = ph.volume.samplePhysical(p - off * n[i]);
    double c = ph.volume.samplePhysical(p);
    if (truthAt(ph, m.flat[i])) {
      frontInk += f, backInk += b, midInk += c, ++nInk;
    } else {
      frontPlain += f, midPlain += c, ++nPlain;
    }
  }
  ASSERT_GT(nInk, 50);
  ASSERT_GT(nPlain, 50);
  frontInk /= nInk, backInk /= nInk, midInk /= nInk, frontPlain /= nPlain, midPlain /= nPlain;
  std::cout << GetParam() << ": ink vertices front " << frontInk << " back " << backInk << " mid "
            << midInk << "; plain front " << frontPlain << " mid " << midPlain << "\n";
  EXPECT_GT(midPlain, 80.0);  // M_curv runs inside the body
  if (t > 0.0) {
    EXPECT_GT(frontInk, 170.0);  // ink on the +n side
    EXPECT_LT(backInk, 120.0);
    EXPECT_LT(frontPlain, 80.0);
  } else {
    EXPECT_GT(midInk, 200.0);  // inclusions inside the body
    EXPECT_LT(midPlain, 150.0);
  }
}

// The thin view sampled straight along the interpolated vertex normals (the
// fit view's r = C_p (0, 0, -1) = -n), without the library's frames or
// renderer: checks the phantom alone.
TEST_P(PhantomEach, SamplingAlongNormalsReproducesTruth) {
  const Phantom& ph = cached(GetParam());
  const MeshPair& m = ph.mesh;
  std::vector<glm::dvec3> n = normalsOf(m);
  glm::dvec3 lo, hi;
  flatBounds(m, lo, hi);
  int W = ph.truth.width, H = ph.truth.height;
  double pixW = (hi.x - lo.x) / W, pixH = (hi.y - lo.y) / H;
  std::vector<double> lum(std::size_t(W) * H, 0.0);
  double step = 0.5 * ph.volume.minSpacing();
  for (const Face& f : m.faces) {
    glm::dvec3 a = m.flat[f[0]], b = m.flat[f[1]], c = m.flat[f[2]];
    int i0 = std::max(0, int(std::floor((std::min({a.x, b.x, c.x}) - lo.x) / pixW - 0.5)));
    int i1 = std::min(W - 1, int(std::ceil((std::max({a.x, b.x, c.x}) - lo.x) / pixW)));
    int j0 = std::max(0, int(std::floor((hi.y - std::max({a.y, b.y, c.y})) / pixH - 0.5)));
    int j1 = std::min(H - 1, int(std::ceil((hi.y - std::min({a.y, b.y, c.y})) / pixH)));
    double det = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        double x = lo.x + (i + 0.5) * pixW, y = hi.y - (j + 0.5) * pixH;
        double wb = ((x - a.x) * (c.y - a.y) - (y - a.y) * (c.x - a.x)) / det;
        double wc = ((b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x)) / det;
        double wa = 1.0 - wb - wc;
        if (wa < -1e-12 || wb < -1e-12 || wc < -1e-12) continue;
        glm::dvec3 p = wa * m.curved[f[0]] + wb * m.curved[f[1]] + wc * m.curved[f[2]];
        glm::dvec3 nn = glm::normalize(wa * n[f[0]] + wb * n[f[1]] + wc * n[f[2]]);
        // Front-to-back from p + front n to p - back n, as spec §2/§3's dvr/mip.
        double color = 0.0, alpha = 0.0, vmax = 0.0;
        int steps = int(std::ceil((ph.meta.front + ph.meta.back) / step));
        double dt = (ph.meta.front + ph.meta.back) / steps;
        for (int k = 0; k < steps; ++k) {
          double tt = -ph.meta.front + (k + 0.5) * dt;
          double v = ph.volume.samplePhysical(p - tt * nn);
          vmax = std::max(vmax, v);
          double s = tfRamp(v, ph.meta.tfMin, ph.meta.tfMax);
          double al = 1.0 - std::pow(1.0 - std::min(s, 1.0), dt / ph.volume.minSpacing());
          color += (1.0 - alpha) * al * s;
          alpha += (1.0 - alpha) * al;
        }
        if (ph.meta.mode == RenderMode::Mip) color = tfRamp(vmax, ph.meta.tfMin, ph.meta.tfMax);
        lum[std::size_t(j) * W + i] = 255.0 * color;
      }
    }
  }
  ImageGray8 mask = thresholdMask(lum, W, H, otsuThreshold(lum));
  double iou = intersectionOverUnion(mask, ph.truth);
  RecordProperty("iou", std::to_string(iou));
  std::cout << GetParam() << ": IoU along normals " << iou << "\n";
  if (iou < 0.85) {
    (void)writePng(outputDir() / ("phantom-" + GetParam() + "-normals-mask.png"), mask);
    (void)writePng(outputDir() / ("phantom-" + GetParam() + "-truth.png"), ph.truth);
  }
  EXPECT_GE(iou, 0.85);
}

// The acceptance test of spec §6: the CPU reference's thin view in the
// `--fit` framing, Otsu-thresholded, matches truth.png: in every mode with
// the phantom's settings (meta.mode is the one it is made for).
TEST_P(PhantomEach, CpuThinViewMatchesTruth) {
  const Phantom& ph = cached(GetParam());
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  Camera cam = Camera::fit(lo, hi, ph.meta.fitWidth, ph.truth.height);
  for (RenderMode mode :
       {RenderMode::Dvr, RenderMode::Mip, RenderMode::Iso, RenderMode::IsoDistance}) {
    std::string tag = GetParam() + "-" + std::string(toString(mode));
    SCOPED_TRACE(tag);
    RenderParams params;
    params.mode = mode;
    params.tfMin = ph.meta.tfMin;
    params.tfMax = ph.meta.tfMax;
    params.iso = ph.meta.iso;
    params.stepVoxels = 0.5;
    CpuRenderStats stats;
    ImageRGBA image = renderThinCpu(ph.volume, shell, cam, params, {}, &stats);
    EXPECT_EQ(stats.nonFinite, 0u);
    std::vector<double> lum = luminance255(image);
    ImageGray8 mask = thresholdMask(lum, image.width, image.height, otsuThreshold(lum));
    double iou = intersectionOverUnion(mask, ph.truth);
    RecordProperty("iou_" + std::string(toString(mode)), std::to_string(iou));
    if (mode == ph.meta.mode) RecordProperty("iou", std::to_string(iou));
    std::cout << tag << ": IoU of the CPU thin view " << iou << "\n";
    if (iou < 0.8) {
      (void)writePng(outputDir() / ("phantom-" + tag + "-thin.png"), image);
      (void)writePng(outputDir() / ("phantom-" + tag + "-thin-mask.png"), mask);
      (void)writePng(outputDir() / ("phantom-" + GetParam() + "-truth.png"), ph.truth);
    }
    EXPECT_GE(iou, 0.8);
  }
}

TEST(Phantom, WritesAllFiles) {
  const Phantom& ph = cached("papyrus");
  std::filesystem::path dir = outputDir() / "phantom-papyrus";
  std::filesystem::remove_all(dir);
  Result<void> r = writePhantom(ph, dir);
  ASSERT_TRUE(r.ok()) << r.error().message();
  for (const char* f : {"volume.nrrd", "curved.obj", "flat.obj", "truth.png", "meta.json"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / f)) << f;
  std::ifstream in(dir / "meta.json");
  nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["name"], "papyrus");
  EXPECT_EQ(j["mode"], "dvr");
  EXPECT_DOUBLE_EQ(j["front"].get<double>(), ph.meta.front);
  EXPECT_DOUBLE_EQ(j["back"].get<double>(), ph.meta.back);
  EXPECT_DOUBLE_EQ(j["tf_min"].get<double>(), ph.meta.tfMin);
  EXPECT_DOUBLE_EQ(j["tf_max"].get<double>(), ph.meta.tfMax);
  EXPECT_DOUBLE_EQ(j["iso"].get<double>(), ph.meta.iso);
  EXPECT_EQ(j["fit_width"], ph.truth.width);
  EXPECT_EQ(j["fit_height"], ph.truth.height);
  EXPECT_EQ(j["volume"]["dims"][0], ph.volume.dims().x);
  Result<ImageGray8> truth = readPngGray(dir / "truth.png");
  ASSERT_TRUE(truth.ok());
  EXPECT_EQ(truth->pixels, ph.truth.pixels);

  // What a user loads back is the phantom: voxels and physical space, and a
  // mesh pair that validates without warnings.
  Result<Volume> volume = loadVolume(dir / "volume.nrrd");
  ASSERT_TRUE(volume.ok()) << volume.error().message();
  EXPECT_EQ(volume->dims(), ph.volume.dims());
  EXPECT_EQ(volume->origin(), ph.volume.origin());
  EXPECT_EQ(volume->spacing(), ph.volume.spacing());
  EXPECT_TRUE(std::equal(volume->bytes().begin(), volume->bytes().end(), ph.volume.bytes().begin(),
                         ph.volume.bytes().end()));
  std::vector<std::string> warnings;
  MeshPairLoadOptions options;
  options.flatPath = dir / "flat.obj";
  Result<MeshPair> mesh = loadMeshPair(dir / "curved.obj", options, &warnings);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message();
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(mesh->curved.size(), ph.mesh.curved.size());
  EXPECT_EQ(mesh->faces, ph.mesh.faces);
  // Positions come back to float precision (about 1e-7 relative, so 1e-4 mm
  // covers coordinates up to a few hundred mm).
  for (std::size_t i = 0; i < ph.mesh.curved.size(); ++i) {
    ASSERT_NEAR(glm::length(mesh->curved[i] - ph.mesh.curved[i]), 0.0, 1e-4);
    ASSERT_NEAR(glm::length(mesh->flat[i] - ph.mesh.flat[i]), 0.0, 1e-4);
  }
}

}  // namespace thinvol
