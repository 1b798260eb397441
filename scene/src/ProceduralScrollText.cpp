// The procedural scroll's text bitmap and its exact box coverage.
#include "ProceduralScrollText.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "scene/Check.hpp"

// stb_easy_font defines all its functions static; the ones we do not call
// would trip -Wunused-function.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

namespace thinvol {

namespace {

// Rows of ten cells: capitals 7 cells tall, 3 cells of line gap.
constexpr int kLinePitch = 10;
const char* const kLines[] = {
    "IN THE BEGINNING WAS THE SCROLL AND THE SCROLL WAS ROLLED",
    "ONLY THE BRICKS THAT THE SHELL TOUCHES ARE EVER READ",
    "TEN THOUSAND CUBED VOXELS AND NOT ONE OF THEM STORED",
    "FLATTEN THE SHEET AND EVERY LINE IS READ AGAIN",
};

}  // namespace

ScrollText::ScrollText() {
  std::vector<char> buffer(1 << 18);
  struct Quad {
    int x0, y0, x1, y1;
  };
  std::vector<Quad> quads;
  int widest = 0, line = 0;
  for (const char* text : kLines) {
    std::string s(text);
    std::vector<char> t(s.begin(), s.end());
    t.push_back('\0');
    const int n = stb_easy_font_print(0.0f, float(line * kLinePitch), t.data(), nullptr,
                                      buffer.data(), int(buffer.size()));
    CHECK(n > 0);
    for (int q = 0; q < n; ++q) {
      const float* a = reinterpret_cast<const float*>(buffer.data() + (q * 4 + 0) * 16);
      const float* b = reinterpret_cast<const float*>(buffer.data() + (q * 4 + 2) * 16);
      quads.push_back({int(std::lround(a[0])), int(std::lround(a[1])), int(std::lround(b[0])),
                       int(std::lround(b[1]))});
      widest = std::max(widest, quads.back().x1);
    }
    ++line;
  }
  w_ = widest + 6;  // a word gap where the line repeats
  h_ = line * kLinePitch;
  bits_.assign(std::size_t(w_) * h_, 0);
  for (const Quad& q : quads)
    for (int y = std::max(q.y0, 0); y < std::min(q.y1, h_); ++y)
      for (int x = std::max(q.x0, 0); x < std::min(q.x1, w_); ++x)
        bits_[std::size_t(y) * w_ + x] = 1;
  sat_.assign(std::size_t(w_ + 1) * (h_ + 1), 0.0);
  for (int y = 1; y <= h_; ++y)
    for (int x = 1; x <= w_; ++x)
      sat_[std::size_t(y) * (w_ + 1) + x] =
          bits_[std::size_t(y - 1) * w_ + (x - 1)] + sat_[std::size_t(y - 1) * (w_ + 1) + x] +
          sat_[std::size_t(y) * (w_ + 1) + x - 1] - sat_[std::size_t(y - 1) * (w_ + 1) + x - 1];
}

bool ScrollText::cell(int x, int y) const {
  x %= w_;
  y %= h_;
  if (x < 0) x += w_;
  if (y < 0) y += h_;
  return bits_[std::size_t(y) * w_ + x] != 0;
}

// The integral of a piecewise-constant bitmap is bilinear inside each cell:
// the bilinear interpolation of the summed-area table is exact.
double ScrollText::local(double x, double y) const {
  const int ix = std::min(int(x), w_ - 1), iy = std::min(int(y), h_ - 1);
  const double fx = x - ix, fy = y - iy;
  const std::size_t s = std::size_t(w_ + 1);
  const double* r0 = sat_.data() + std::size_t(iy) * s + ix;
  const double* r1 = r0 + s;
  return (1.0 - fy) * ((1.0 - fx) * r0[0] + fx * r0[1]) + fy * ((1.0 - fx) * r1[0] + fx * r1[1]);
}

// With x = qx w + rx, y = qy h + ry: qx qy full tiles, qx strips of full
// width and height ry, qy of width rx and full height, and the remainder.
double ScrollText::integral(double x, double y) const {
  const double qx = std::floor(x / w_), qy = std::floor(y / h_);
  const double rx = std::clamp(x - qx * w_, 0.0, double(w_));
  const double ry = std::clamp(y - qy * h_, 0.0, double(h_));
  return qx * qy * local(w_, h_) + qx * local(w_, ry) + qy * local(rx, h_) + local(rx, ry);
}

ScrollText::Span ScrollText::span(double x, double size, int period) {
  Span s;
  const double r = 0.5 * size;
  s.lo = x - r;
  s.hi = x + r;
  if (size > 1.0) return s;
  const double c = std::floor(s.lo);
  s.w0 = std::min(c + 1.0, s.hi) - s.lo;
  s.w1 = size - s.w0;
  double m = std::fmod(c, double(period));
  if (m < 0.0) m += period;
  s.cell = std::min(int(m), period - 1);
  return s;
}

double ScrollText::coverage(const Span& sx, const Span& sy, double size) const {
  if (size <= 1.0) {
    const std::uint8_t* row0 = bits_.data() + std::size_t(sy.cell) * w_;
    const std::uint8_t* row1 = bits_.data() + std::size_t(sy.cell + 1 == h_ ? 0 : sy.cell + 1) * w_;
    const int x1 = sx.cell + 1 == w_ ? 0 : sx.cell + 1;
    double sum = sy.w0 * (sx.w0 * row0[sx.cell] + (sx.w1 > 0.0 ? sx.w1 * row0[x1] : 0.0));
    if (sy.w1 > 0.0)
      sum += sy.w1 * (sx.w0 * row1[sx.cell] + (sx.w1 > 0.0 ? sx.w1 * row1[x1] : 0.0));
    return std::clamp(sum / (size * size), 0.0, 1.0);
  }
  const double sum = integral(sx.hi, sy.hi) - integral(sx.lo, sy.hi) - integral(sx.hi, sy.lo) +
                     integral(sx.lo, sy.lo);
  return std::clamp(sum / (size * size), 0.0, 1.0);
}

}  // namespace thinvol
