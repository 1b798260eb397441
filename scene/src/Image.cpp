#include "scene/Image.hpp"

#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "scene/AtomicFile.hpp"

namespace thinvol {

namespace {

std::uint8_t to8(double v) {
  return std::uint8_t(std::clamp(std::lround(v * 255.0), 0L, 255L));
}

void appendBytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<unsigned char>*>(context);
  auto* p = static_cast<unsigned char*>(data);
  out->insert(out->end(), p, p + size);
}

Result<void> writeEncoded(const std::filesystem::path& path, int w, int h, int comps,
                          const void* pixels) {
  std::vector<unsigned char> png;
  if (!stbi_write_png_to_func(appendBytes, &png, w, h, comps, pixels, w * comps))
    return ioError(path.string(), "cannot encode PNG");
  return writeBytesAtomically(path, png.data(), png.size());
}

}  // namespace

Result<void> writePng(const std::filesystem::path& path, const ImageRGBA& image) {
  CHECK(image.width > 0 && image.height > 0);
  std::vector<std::uint8_t> bytes(std::size_t(image.width) * image.height * 4);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    glm::vec4 p = image.pixels[i];
    double a = std::clamp(double(p.a), 0.0, 1.0);
    // Straight alpha in the file: un-premultiply where there is coverage.
    double inv = a > 0.0 ? 1.0 / a : 0.0;
    bytes[4 * i + 0] = to8(p.r * inv);
    bytes[4 * i + 1] = to8(p.g * inv);
    bytes[4 * i + 2] = to8(p.b * inv);
    bytes[4 * i + 3] = to8(a);
  }
  return writeEncoded(path, image.width, image.height, 4, bytes.data());
}

Result<void> writePng(const std::filesystem::path& path, const ImageGray8& image) {
  CHECK(image.width > 0 && image.height > 0);
  return writeEncoded(path, image.width, image.height, 1, image.pixels.data());
}

Result<ImageRGBA> readPngRGBA(const std::filesystem::path& path) {
  int w = 0, h = 0, n = 0;
  std::unique_ptr<unsigned char, void (*)(void*)> data(stbi_load(path.c_str(), &w, &h, &n, 4),
                                                       stbi_image_free);
  if (!data)
    return badInput(path.string(), std::string("not a readable image: ") + stbi_failure_reason());
  ImageRGBA img(w, h);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    float a = data.get()[4 * i + 3] / 255.0f;
    img.pixels[i] = glm::vec4(data.get()[4 * i] / 255.0f * a, data.get()[4 * i + 1] / 255.0f * a,
                              data.get()[4 * i + 2] / 255.0f * a, a);
  }
  return img;
}

Result<ImageGray8> readPngGray(const std::filesystem::path& path) {
  int w = 0, h = 0, n = 0;
  std::unique_ptr<unsigned char, void (*)(void*)> data(stbi_load(path.c_str(), &w, &h, &n, 1),
                                                       stbi_image_free);
  if (!data)
    return badInput(path.string(), std::string("not a readable image: ") + stbi_failure_reason());
  ImageGray8 img(w, h);
  std::copy(data.get(), data.get() + img.pixels.size(), img.pixels.begin());
  return img;
}

std::vector<double> luminance255(const ImageRGBA& image) {
  std::vector<double> out(image.pixels.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const glm::vec4& p = image.pixels[i];
    out[i] = 255.0 * std::clamp(0.2126 * p.r + 0.7152 * p.g + 0.0722 * p.b, 0.0, 1.0);
  }
  return out;
}

ImageDiff compareImages(const ImageRGBA& a, const ImageRGBA& b) {
  CHECK(a.width == b.width && a.height == b.height);
  ImageDiff d;
  double sum = 0.0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    for (int c = 0; c < 4; ++c) {
      double e = 255.0 * (double(a.pixels[i][c]) - double(b.pixels[i][c]));
      sum += e * e;
      d.maxAbs = std::max(d.maxAbs, std::abs(e));
    }
  }
  d.rmse = a.pixels.empty() ? 0.0 : std::sqrt(sum / (4.0 * double(a.pixels.size())));
  return d;
}

double otsuThreshold(const std::vector<double>& values) {
  std::array<double, 256> hist{};
  for (double v : values) hist[std::size_t(std::clamp(std::lround(v), 0L, 255L))] += 1.0;
  double total = double(values.size()), sumAll = 0.0;
  for (int i = 0; i < 256; ++i) sumAll += i * hist[i];
  double wB = 0.0, sumB = 0.0, best = -1.0;
  int bestT = 0;
  for (int t = 0; t < 256; ++t) {
    wB += hist[t];
    if (wB == 0.0) continue;
    double wF = total - wB;
    if (wF == 0.0) break;
    sumB += t * hist[t];
    double mB = sumB / wB, mF = (sumAll - sumB) / wF;
    double between = wB * wF * (mB - mF) * (mB - mF);
    if (between > best) {
      best = between;
      bestT = t;
    }
  }
  return bestT;
}

ImageGray8 thresholdMask(const std::vector<double>& values, int width, int height,
                         double threshold) {
  CHECK(values.size() == std::size_t(width) * height);
  ImageGray8 m(width, height);
  for (std::size_t i = 0; i < values.size(); ++i)
    m.pixels[i] = values[i] > threshold + 0.5 ? 255 : 0;
  return m;
}

double intersectionOverUnion(const ImageGray8& a, const ImageGray8& b) {
  CHECK(a.width == b.width && a.height == b.height);
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    bool x = a.pixels[i] > 127, y = b.pixels[i] > 127;
    inter += x && y;
    uni += x || y;
  }
  return uni == 0 ? 1.0 : double(inter) / double(uni);
}

}  // namespace thinvol
