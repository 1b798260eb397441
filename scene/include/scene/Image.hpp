// Images: RGBA float images (premultiplied: rgb is the colour composited over
// black, a the accumulated opacity), 8-bit masks, PNG I/O through stb, and the
// metrics used to compare renders (RMSE in 8-bit units, Otsu, IoU).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Result.hpp"

namespace thinvol {

struct ImageRGBA {
  int width = 0, height = 0;
  std::vector<glm::vec4> pixels;  // row-major, row 0 at the top

  ImageRGBA() = default;
  ImageRGBA(int w, int h) : width(w), height(h), pixels(std::size_t(w) * h, glm::vec4(0.0f)) {}
  glm::vec4& at(int x, int y) { return pixels[std::size_t(y) * width + x]; }
  const glm::vec4& at(int x, int y) const { return pixels[std::size_t(y) * width + x]; }
};

struct ImageGray8 {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;

  ImageGray8() = default;
  ImageGray8(int w, int h) : width(w), height(h), pixels(std::size_t(w) * h, 0) {}
  std::uint8_t& at(int x, int y) { return pixels[std::size_t(y) * width + x]; }
  std::uint8_t at(int x, int y) const { return pixels[std::size_t(y) * width + x]; }
};

// PNG files store straight (non-premultiplied) alpha; these convert.
// Writes are atomic (temp + rename).
Result<void> writePng(const std::filesystem::path& path, const ImageRGBA& image);
Result<void> writePng(const std::filesystem::path& path, const ImageGray8& image);
Result<ImageRGBA> readPngRGBA(const std::filesystem::path& path);
Result<ImageGray8> readPngGray(const std::filesystem::path& path);

// Luminance (Rec. 709) of the premultiplied colour, in [0, 255].
std::vector<double> luminance255(const ImageRGBA& image);

// RMSE and maximum absolute difference over all four premultiplied channels, in 8-bit units.
struct ImageDiff {
  double rmse = 0.0;
  double maxAbs = 0.0;
};
ImageDiff compareImages(const ImageRGBA& a, const ImageRGBA& b);

// Otsu's threshold of values in [0, 255] (256 bins); mask = value > threshold.
double otsuThreshold(const std::vector<double>& values);
ImageGray8 thresholdMask(const std::vector<double>& values, int width, int height,
                         double threshold);

// Intersection over union of two masks (pixel > 127 counts as set).
double intersectionOverUnion(const ImageGray8& a, const ImageGray8& b);

}  // namespace thinvol
