#include "StressCases.hpp"

#include <cmath>

#include "BenchContext.hpp"
#include "scene/Shell.hpp"

namespace thinvol::bench {

namespace {

const char* const kKinds[] = {"degenerate", "sliver",      "collinear_ring",
                              "crease_180", "random_fold", "bumps"};

double uniform(std::mt19937_64& rng, double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(rng);
}

glm::dmat3 randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  glm::dvec3 a = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
  glm::dvec3 t = std::abs(a.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  glm::dvec3 b = glm::normalize(glm::cross(a, t));
  return glm::dmat3(a, b, glm::cross(a, b));
}

// The pathology on a unit sheet (flat in [0, 1]², curved in unit coordinates).
MeshPair unitSheet(const std::string& kind, std::mt19937_64& rng) {
  const int n = 4;
  if (kind == "collinear_ring") {
    // A vertex whose only face is a sliver in M_flat: S singular.
    MeshPair m;
    double e = std::pow(10.0, uniform(rng, -12.0, -3.0));
    m.flat = {{0, 0, 0}, {0.5, e, 0}, {1, 0, 0}, {0.5, 1, 0}};
    m.curved = {{0, 0, 0}, {0.5, 0, uniform(rng, -0.2, 0.2)}, {1, 0, 0}, {0.5, 1, 0}};
    m.faces = {{0, 1, 2}, {1, 3, 2}};
    return m;
  }
  if (kind == "crease_180") {
    // Folded flat onto itself along u = 1/2 (the far half lies on the near one).
    // An odd grid: the cells across the crease fold to zero area and their
    // vertex normals point opposite ways (the fold fallback inside them).
    double gap = uniform(rng, 0.0, 1.0) < 0.5 ? 0.0 : std::pow(10.0, uniform(rng, -9.0, -2.0));
    return gridSheet(n + 1, n + 1, 1.0, 1.0, [&](double u, double v) {
      return u <= 0.5 ? glm::dvec3(u, v, 0.0) : glm::dvec3(1.0 - u, v, gap * (u - 0.5));
    });
  }
  if (kind == "random_fold") {
    // A fold by a random angle along a random line through the sheet.
    double angle = glm::radians(uniform(rng, 0.0, 1.0) < 0.2 ? 179.9 : uniform(rng, 1.0, 179.9));
    double phi = uniform(rng, 0.0, M_PI);
    glm::dvec2 d(std::cos(phi), std::sin(phi)), c(uniform(rng, 0.2, 0.8), uniform(rng, 0.2, 0.8));
    glm::dvec2 nrm(-d.y, d.x);
    return gridSheet(n, n, 1.0, 1.0, [&](double u, double v) {
      glm::dvec2 p(u, v);
      double s = glm::dot(p - c, nrm);
      if (s <= 0.0) return glm::dvec3(u, v, 0.0);
      glm::dvec2 base = p - s * nrm;
      return glm::dvec3(base + s * std::cos(angle) * nrm, s * std::sin(angle));
    });
  }
  if (kind == "bumps") {
    double amp = std::pow(10.0, uniform(rng, -3.0, 0.3));
    std::vector<double> h((n + 1) * (n + 1));
    for (double& x : h) x = uniform(rng, -amp, amp);
    return gridSheet(n, n, 1.0, 1.0, [&](double u, double v) {
      int i = int(std::lround(u * n)), j = int(std::lround(v * n));
      return glm::dvec3(u, v, h[std::size_t(j) * (n + 1) + i]);
    });
  }
  MeshPair m = gridSheet(n, n, 1.0, 1.0, [&](double u, double v) {
    return glm::dvec3(u, v, 0.1 * std::sin(3.0 * u) * std::cos(2.0 * v));
  });
  std::uniform_int_distribution<int> interior(1, n - 1);
  int i = interior(rng), j = interior(rng);
  std::uint32_t a = std::uint32_t(j * (n + 1) + i);
  if (kind == "degenerate") {
    // Collapse a vertex onto a neighbour in M_curv: zero-area faces around it.
    std::uint32_t b = a + (uniform(rng, 0.0, 1.0) < 0.5 ? 1 : n + 1);
    m.curved[a] = m.curved[b];
    if (uniform(rng, 0.0, 1.0) < 0.3) m.curved[a + n + 1] = m.curved[b];
  } else {  // sliver: a vertex pushed almost onto the line of two neighbours
    double e = std::pow(10.0, uniform(rng, -12.0, -4.0));
    glm::dvec3 l = m.curved[a - 1], r = m.curved[a + 1];
    m.curved[a] = 0.5 * (l + r) + glm::dvec3(0.0, e, 0.0);
    m.flat[a].x += uniform(rng, -0.2, 0.2) / n;
  }
  return m;
}

}  // namespace

StressCase makeStressCase(int index, std::mt19937_64& rng) {
  StressCase c;
  c.kind = kKinds[index % std::size(kKinds)];
  MeshPair unit = unitSheet(c.kind, rng);
  c.scale = std::pow(10.0, uniform(rng, -3.0, 5.0));
  c.offset = uniform(rng, 0.0, 1.0) < 0.25 ? 0.0 : std::pow(10.0, uniform(rng, 0.0, 6.0));
  std::normal_distribution<double> g;
  glm::dvec3 offsetDir = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
  glm::dvec3 offset = c.offset * offsetDir;
  glm::dmat3 rot = randomRotation(rng);
  for (std::size_t v = 0; v < unit.curved.size(); ++v) {
    c.mesh.curved.push_back(offset + c.scale * (rot * unit.curved[v]));
    c.mesh.flat.push_back(glm::dvec3(offset.x, offset.y, 0.0) + c.scale * unit.flat[v]);
  }
  c.mesh.faces = unit.faces;

  // Segments: 5% of the sheet's size, or zero, inverted (both negative), mixed.
  const double t = 0.05 * c.scale;
  const char* const segments[] = {"normal", "zero", "inverted", "mixed"};
  c.segment = segments[std::uniform_int_distribution<int>(0, 3)(rng)];
  for (std::size_t v = 0; v < c.mesh.curved.size(); ++v) {
    std::string s =
        c.segment == "mixed" ? segments[std::uniform_int_distribution<int>(0, 2)(rng)] : c.segment;
    double f = t * uniform(rng, 0.2, 1.0), b = t * uniform(rng, 0.2, 1.0);
    if (s == "zero") f = b = 0.0;
    if (s == "inverted") f = -f, b = -0.5 * b;
    c.front.push_back(f);
    c.back.push_back(b);
  }

  // 8³ random voxels over M_curv's box, padded by the segment length.
  glm::dvec3 lo, hi;
  boundingBox(c.mesh.curved, lo, hi);
  lo -= glm::dvec3(t);
  hi += glm::dvec3(t);
  c.volume = Volume(glm::ivec3(8), VoxelType::U8);
  glm::dvec3 spacing = glm::max((hi - lo) / 7.0, glm::dvec3(1e-3 * c.scale));
  c.volume.setSpacing(spacing);
  c.volume.setOrigin(lo);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) c.volume.setVoxel(i, j, k, byte(rng));
  c.volume.updateStatistics();

  // A view up to 89.9° from M_flat's normal (10% exactly at 89.9°).
  c.viewDegrees = uniform(rng, 0.0, 1.0) < 0.1 ? 89.9 : uniform(rng, 0.0, 89.9);
  double theta = glm::radians(c.viewDegrees), phi = uniform(rng, 0.0, 2.0 * M_PI);
  glm::dvec3 flo, fhi;
  boundingBox(c.mesh.flat, flo, fhi);
  glm::dvec3 centre = 0.5 * (flo + fhi);
  glm::dvec3 dir(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
  Camera& cam = c.camera;
  cam.width = cam.height = 16;
  cam.kind = uniform(rng, 0.0, 1.0) < 0.7 ? Camera::Kind::Orthographic : Camera::Kind::Perspective;
  cam.target = centre;
  cam.eye = centre + 3.0 * c.scale * dir;
  cam.up = c.viewDegrees > 45.0 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
  cam.fovYDegrees = 40.0;
  cam.orthoWidth = cam.orthoHeight = 1.5 * c.scale;

  RenderParams& p = c.params;
  p.mode = RenderMode(std::uniform_int_distribution<int>(0, 3)(rng));
  const double steps[] = {0.25, 0.5, 1.0, 2.0};
  p.stepVoxels = steps[std::uniform_int_distribution<int>(0, 3)(rng)];
  p.tfMin = 50.0;
  p.tfMax = 200.0;
  p.iso = 128.0;
  return c;
}

}  // namespace thinvol::bench
