#include "scene/Annotation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "TriangleBvh.hpp"
#include "scene/Frames.hpp"

// Debian's libstb-dev: static functions only, some unused here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wconversion"
#include <stb/stb_easy_font.h>
#pragma GCC diagnostic pop

namespace thinvol {

std::string orientationLabel(const glm::dvec3& d) {
  const char pos[3] = {'L', 'P', 'S'}, neg[3] = {'R', 'A', 'I'};
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int a, int b) { return std::abs(d[a]) > std::abs(d[b]); });
  std::string s;
  if (!(std::abs(d[order[0]]) > 0.0)) return s;
  for (int k = 0; k < 2; ++k) {
    const int a = order[k];
    if (k == 1 && std::abs(d[a]) < 0.5 * std::abs(d[order[0]])) break;
    s += d[a] > 0.0 ? pos[a] : neg[a];
  }
  return s;
}

namespace {

// Where a pixel's ray meets M_flat's plane (z = 0), or false.
bool onFlatPlane(const Camera& c, double i, double j, glm::dvec3& p) {
  const Ray r = c.pixelRay(int(i), int(j));
  if (!(std::abs(r.direction.z) > 1e-12)) return false;
  const double t = -r.origin.z / r.direction.z;
  if (!(t > 0.0)) return false;
  p = r.origin + t * r.direction;
  return true;
}

double roundLength(double mm) {
  const double e = std::pow(10.0, std::floor(std::log10(mm)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * e <= mm) return m * e;
  return e;
}

}  // namespace

namespace {

ViewAnnotation annotate(const Shell& shell, const TriangleBvh& bvh, const Camera& camera) {
  ViewAnnotation a;
  if (shell.mesh.faces.empty() || camera.width < 2 || camera.height < 2) return a;
  const int ci = camera.width / 2, cj = camera.height / 2;
  const Ray ray = camera.pixelRay(ci, cj);
  TriangleHit hit;
  if (!bvh.intersect(ray, 0.0, 1e300, hit)) return a;
  const Face& f = shell.mesh.faces[hit.face];
  const auto& c = shell.mesh.curved;
  const Frame cp = interpolateFrame(shell.frames[f[0]], shell.frames[f[1]], shell.frames[f[2]],
                                    hit.bary, faceNormal(c[f[0]], c[f[1]], c[f[2]]), nullptr,
                                    shell.tolerances);
  const glm::dvec3 right = transformRay(cp, camera.right()), up = transformRay(cp, camera.trueUp());
  a.right = orientationLabel(right);
  a.left = orientationLabel(-right);
  a.up = orientationLabel(up);
  a.down = orientationLabel(-up);
  glm::dvec3 p0, p1;
  if (!onFlatPlane(camera, ci, cj, p0) || !onFlatPlane(camera, ci + 1, cj, p1)) return a;
  a.mmPerPixel = glm::length(p1 - p0);
  if (!(a.mmPerPixel > 0.0)) return a;
  a.barMm = roundLength(0.2 * camera.width * a.mmPerPixel);
  a.barPixels = std::max(1, int(std::lround(a.barMm / a.mmPerPixel)));
  a.valid = true;
  return a;
}

}  // namespace

ViewAnnotation annotateThinView(const Shell& shell, const Camera& camera) {
  return ThinViewAnnotator(shell).at(camera);
}

ThinViewAnnotator::ThinViewAnnotator(const Shell& shell)
    : shell_(shell), bvh_(std::make_unique<TriangleBvh>(shell.mesh.flat, shell.mesh.faces)) {}

ThinViewAnnotator::~ThinViewAnnotator() = default;

ViewAnnotation ThinViewAnnotator::at(const Camera& camera) const {
  return annotate(shell_, *bvh_, camera);
}

namespace {

// Text as stb_easy_font's quads (axis-aligned), filled at integer scale.
void drawText(ImageRGBA& img, int x, int y, const std::string& text, int scale,
              const glm::vec4& colour) {
  static thread_local std::vector<char> buffer(64 * 1024);
  const int quads = stb_easy_font_print(0.0f, 0.0f, const_cast<char*>(text.c_str()), nullptr,
                                        buffer.data(), int(buffer.size()));
  const float* v = reinterpret_cast<const float*>(buffer.data());
  for (int q = 0; q < quads; ++q) {
    const float* quad = v + q * 16;  // 4 vertices of x, y, z, colour
    const float x0 = quad[0], y0 = quad[1], x1 = quad[8], y1 = quad[9];
    for (int py = int(y0 * scale); py < int(y1 * scale); ++py)
      for (int px = int(x0 * scale); px < int(x1 * scale); ++px) {
        const int X = x + px, Y = y + py;
        if (X >= 0 && Y >= 0 && X < img.width && Y < img.height) img.at(X, Y) = colour;
      }
  }
}

// White text with a one-pixel dark outline, its box's top-left at (x, y).
void drawLabel(ImageRGBA& img, int x, int y, const std::string& text, int scale) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (dx || dy) drawText(img, x + dx, y + dy, text, scale, glm::vec4(0, 0, 0, 1));
  drawText(img, x, y, text, scale, glm::vec4(1, 1, 1, 1));
}

void fillRect(ImageRGBA& img, int x0, int y0, int x1, int y1, const glm::vec4& c) {
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) img.at(x, y) = c;
}

}  // namespace

void drawAnnotation(ImageRGBA& img, const ViewAnnotation& a) {
  if (!a.valid) return;
  const int s = img.width >= 400 ? 2 : 1;
  auto width = [&](const std::string& t) {
    return stb_easy_font_width(const_cast<char*>(t.c_str())) * s;
  };
  const int h = stb_easy_font_height(const_cast<char*>("L")) * s, m = 3 * s;
  drawLabel(img, (img.width - width(a.up)) / 2, m, a.up, s);
  drawLabel(img, (img.width - width(a.down)) / 2, img.height - h - m, a.down, s);
  drawLabel(img, m, (img.height - h) / 2, a.left, s);
  drawLabel(img, img.width - width(a.right) - m, (img.height - h) / 2, a.right, s);
  // The bar, bottom left, its length to its right (clear of the left and
  // bottom labels also on a picture only a few lines high).
  const int x0 = 2 * m, y1 = img.height - 2 * m - h, th = std::max(2, s * 2);
  fillRect(img, x0 - 1, y1 - th - 1, x0 + a.barPixels + 1, y1 + 1, glm::vec4(0, 0, 0, 1));
  fillRect(img, x0, y1 - th, x0 + a.barPixels, y1, glm::vec4(1, 1, 1, 1));
  char text[32];
  std::snprintf(text, sizeof text, "%g mm", a.barMm);
  drawLabel(img, x0 + a.barPixels + 2 * m, y1 - (th + h) / 2, text, s);
}

}  // namespace thinvol
