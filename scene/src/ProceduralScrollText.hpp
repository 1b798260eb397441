// The procedural scroll's writing: a few lines of capitals (stb_easy_font,
// strokes one cell wide) in a bitmap that tiles the sheet in both
// directions, with its summed-area table, so that the coverage of any
// axis-aligned square (a voxel's box filter, at any level) is exact and O(1).
#pragma once

#include <cstdint>
#include <vector>

namespace thinvol {

class ScrollText {
 public:
  ScrollText();
  // A square's extent along one axis: for squares up to one cell wide the
  // (at most two) cells it overlaps and the overlaps, else its ends (for the
  // summed-area table). Per column / per slice, so the voxel loop only sums.
  struct Span {
    int cell = 0;               // the first cell, wrapped into the period
    double w0 = 0.0, w1 = 0.0;  // overlap with it and with the next one
    double lo = 0.0, hi = 0.0;
  };
  Span spanX(double x, double size) const { return span(x, size, w_); }
  Span spanY(double y, double size) const { return span(y, size, h_); }
  // Mean ink over the square (sx x sy, side size), in cells: x along the
  // sheet, y downwards (rows of text from the top).
  double coverage(const Span& sx, const Span& sy, double size) const;
  double coverage(double x, double y, double size) const {
    return coverage(spanX(x, size), spanY(y, size), size);
  }
  int width() const { return w_; }
  int height() const { return h_; }
  bool cell(int x, int y) const;  // periodic

 private:
  int w_ = 0, h_ = 0;
  std::vector<std::uint8_t> bits_;            // w_ x h_, x fastest
  std::vector<double> sat_;                   // (w_ + 1) x (h_ + 1): ink in [0, x) x [0, y)
  double integral(double x, double y) const;  // periodic, from (0, 0)
  double local(double x, double y) const;     // x in [0, w], y in [0, h]
  static Span span(double x, double size, int period);
};

}  // namespace thinvol
