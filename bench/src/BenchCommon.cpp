// The bench's shared pieces: sizes per run, the timing helper, cameras,
// synthetic sheets and volumes, and the truth comparison.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>

#include "BenchContext.hpp"
#include "scene/Check.hpp"
#include "scene/Phantoms.hpp"
#include "scene/Shell.hpp"

namespace thinvol::bench {

BenchSizes sizesFor(const BenchConfig& config) {
  BenchSizes s;
  switch (config.size) {
    case BenchSize::Full:
      s.sweepPixels = 128 * 128;
      s.warmup = 2;
      s.repeats = 15;
      s.scalingRepeats = 10;
      s.stressCases = 10'000;
      s.imageSides = {256, 512, 1024, 2048};
      s.volumeSides = {64, 128, 256, 512};
      s.meshFaces = {1'000, 10'000, 100'000, 1'000'000};
      s.table1MaxBytes = 1.2e9;
      s.table1Side = 512;
      break;
    case BenchSize::Quick:
      // Two phantoms (the two with writing), ESS on only at 0.5 voxel, no
      // coarse pre-integrated steps; scaling with 5 timed renders per point.
      s.phantoms = {"scroll", "papyrus"};
      s.sweepPixels = 64 * 64;
      s.essEveryStep = false;
      s.preintegratedExtraSteps = false;
      s.warmup = 1;
      s.repeats = 10;
      s.scalingRepeats = 5;
      s.stressCases = 1'000;
      s.imageSides = {256, 512, 1024};
      s.volumeSides = {64, 128};
      s.meshFaces = {1'000, 10'000, 100'000};
      s.table1MaxBytes = 80e6;
      s.table1Side = 256;
      break;
    case BenchSize::Tiny:
      // Tests: one phantom, two modes, 3 timed renders (not the median of 10).
      s.phantoms = {"scroll"};
      s.modes = {RenderMode::Dvr, RenderMode::Mip};
      s.sweepPixels = 32 * 32;
      s.essEveryStep = false;
      s.preintegratedExtraSteps = false;
      s.warmup = 1;
      s.repeats = 3;
      s.scalingRepeats = 1;
      s.stressCases = 50;
      s.imageSides = {64};
      s.volumeSides = {32};
      s.meshFaces = {1'000};
      s.table1MaxBytes = 0.0;
      s.table1Side = 64;
      break;
  }
  if (s.phantoms.empty()) s.phantoms = phantomNames();
  if (s.modes.empty())
    s.modes = {RenderMode::Dvr, RenderMode::Iso, RenderMode::IsoDistance, RenderMode::Mip};
  if (config.stressCases >= 0) s.stressCases = config.stressCases;
  return s;
}

Result<GpuScene> loadGpuScene(gpu::Renderer& renderer, std::string_view phantom) {
  auto ph = makePhantom(phantom);
  if (!ph) return ph.error();
  Shell shell = Shell::build(ph->mesh, ph->meta.front, ph->meta.back);
  GpuScene scene{std::move(*ph), std::move(shell)};
  TV_TRY(renderer.setVolume(scene.phantom.volume));
  TV_TRY(renderer.setShell(scene.shell));
  return scene;
}

double median(std::vector<double> v) {
  CHECK(!v.empty());
  std::sort(v.begin(), v.end());
  std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::optional<double> gpuRatio(double a, double b) {
  if (!(a > 0.0 && b > 0.0)) return std::nullopt;
  return a / b;
}

std::string putGpuRatio(nlohmann::json& out, const char* name, std::optional<double> ratio) {
  if (!ratio) {
    out["ratios_not_measured"][name] = "the device reports no GPU timestamps";
    return "not measured (no GPU timestamps)";
  }
  out["ratios"][name] = *ratio;
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", *ratio);
  return text;
}

Result<Timing> timeRender(gpu::Renderer& renderer, const GpuRender& render, int warmup,
                          int repeats) {
  CHECK(repeats > 0);
  Timing t;
  std::vector<double> gpu, wall;
  for (int i = 0; i < warmup + repeats; ++i) {
    gpu::GpuRenderStats stats;
    renderer.invalidate();
    auto t0 = std::chrono::steady_clock::now();
    auto image = render(&stats);
    auto t1 = std::chrono::steady_clock::now();
    if (!image) return image.error();
    if (i < warmup) continue;
    if (stats.gpuMs >= 0.0) gpu.push_back(stats.gpuMs);
    wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (i + 1 == warmup + repeats) t.image = std::move(*image);
  }
  t.gpuMs = gpu.empty() ? -1.0 : median(gpu);
  t.frameMs = median(wall);
  return t;
}

Result<std::vector<Timing>> timeRenderRounds(gpu::Renderer& renderer,
                                             std::span<const GpuRender> renders, int warmup,
                                             int repeats) {
  CHECK(repeats > 0 && !renders.empty());
  // In rounds a, b, c, a, b, c, ...: all see the same machine load and
  // caches, so that their ratios are as fair as one run can make them.
  const std::size_t n = renders.size();
  std::vector<std::vector<double>> gpu(n), wall(n);
  std::vector<Timing> t(n);
  for (int i = 0; i < warmup + repeats; ++i)
    for (std::size_t k = 0; k < n; ++k) {
      gpu::GpuRenderStats stats;
      renderer.invalidate();
      auto t0 = std::chrono::steady_clock::now();
      auto image = renders[k](&stats);
      auto t1 = std::chrono::steady_clock::now();
      if (!image) return image.error();
      if (i < warmup) continue;
      if (stats.gpuMs >= 0.0) gpu[k].push_back(stats.gpuMs);
      wall[k].push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      if (i + 1 == warmup + repeats) t[k].image = std::move(*image);
    }
  for (std::size_t k = 0; k < n; ++k) {
    t[k].gpuMs = gpu[k].empty() ? -1.0 : median(gpu[k]);
    t[k].frameMs = median(wall[k]);
  }
  return t;
}

Result<std::pair<Timing, Timing>> timeRenderPair(gpu::Renderer& renderer, const GpuRender& a,
                                                 const GpuRender& b, int warmup, int repeats) {
  const GpuRender both[] = {a, b};
  auto t = timeRenderRounds(renderer, both, warmup, repeats);
  if (!t) return t.error();
  return std::pair<Timing, Timing>(std::move((*t)[0]), std::move((*t)[1]));
}

nlohmann::json psnrOf(double rmse) {
  if (!(rmse > 0.0)) return nullptr;
  return 20.0 * std::log10(255.0 / rmse);
}

Camera fitCameraForPixels(const MeshPair& mesh, int pixels) {
  glm::dvec3 lo, hi;
  boundingBox(mesh.flat, lo, hi);
  double aspect = (hi.x - lo.x) / std::max(1e-30, hi.y - lo.y);
  int w = std::max(1, int(std::lround(std::sqrt(double(pixels) * aspect))));
  return Camera::fit(lo, hi, w, Camera::fitHeight(lo, hi, w));
}

Camera contextCamera(const Volume& volume, int width, int height) {
  // As ViewOptions' resolveView for --context without --eye/--target.
  Camera c;
  c.width = width;
  c.height = height;
  c.kind = Camera::Kind::Perspective;
  c.fovYDegrees = 40.0;
  glm::dvec3 a = volume.indexToPhysical(glm::dvec3(0.0));
  glm::dvec3 b = volume.indexToPhysical(glm::dvec3(volume.dims() - glm::ivec3(1)));
  glm::dvec3 centre = 0.5 * (a + b);
  double radius = 0.5 * glm::length(b - a);
  double dist = radius / std::sin(0.5 * glm::radians(c.fovYDegrees)) * 1.05;
  c.target = centre;
  c.eye = centre + dist * glm::normalize(glm::dvec3(0.55, -1.0, 0.45));
  c.up = glm::dvec3(0, 0, 1);
  c.orthoHeight = 2.2 * radius;
  c.orthoWidth = c.orthoHeight * double(width) / double(height);
  return c;
}

MeshPair gridSheet(int nx, int ny, double w, double h,
                   const std::function<glm::dvec3(double, double)>& curved) {
  CHECK(nx >= 1 && ny >= 1);
  MeshPair m;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      double u = w * double(i) / nx, v = h * double(j) / ny;
      m.flat.emplace_back(u, v, 0.0);
      m.curved.push_back(curved(u, v));
    }
  auto id = [nx](int i, int j) { return std::uint32_t(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

void gridForFaces(int faces, double w, double h, int& nx, int& ny) {
  double cells = std::max(1.0, faces / 2.0);
  double side = std::sqrt(w * h / cells);
  nx = std::max(1, int(std::lround(w / side)));
  ny = std::max(1, int(std::lround(cells / nx)));
}

double sheetHeight(glm::ivec3 dims, double u) {
  return 0.5 * (dims.z - 1) + 0.125 * dims.z * std::sin(2.0 * M_PI * u / (0.5 * dims.x));
}

Volume syntheticSheetVolume(glm::ivec3 dims) {
  Volume v(dims, VoxelType::U8);
  std::span<std::byte> bytes = v.bytes();
  // A sheet about 3 voxels thick around sheetHeight, with ink-like blocks and
  // a fibre texture, so that every mode has something to find; written as
  // bytes (the Table 1 volumes have up to 10^9 voxels).
  std::vector<double> pattern(std::size_t(dims.x) * dims.y);
  for (int j = 0; j < dims.y; ++j)
    for (int i = 0; i < dims.x; ++i) {
      bool ink = ((i / 8) + (j / 8)) % 3 == 0;
      double fibre = 0.5 + 0.5 * std::sin(0.7 * i + 0.3 * j);
      pattern[std::size_t(j) * dims.x + i] = 150.0 * (0.7 + 0.3 * fibre) + (ink ? 80.0 : 0.0);
    }
  std::vector<double> zs(dims.x);
  for (int i = 0; i < dims.x; ++i) zs[i] = sheetHeight(dims, i);
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        double d = k - zs[i];
        double value = 20.0;
        if (std::abs(d) < 8.0)
          value += std::exp(-d * d / 4.5) * pattern[std::size_t(j) * dims.x + i];
        bytes[v.linearIndex(i, j, k)] = std::byte(std::uint8_t(std::min(255.0, value + 0.5)));
      }
  v.updateStatistics();
  return v;
}

ImageGray8 downsampleMask(const ImageGray8& mask, int width, int height) {
  std::vector<double> sum(std::size_t(width) * height, 0.0), count(sum.size(), 0.0);
  for (int j = 0; j < mask.height; ++j)
    for (int i = 0; i < mask.width; ++i) {
      int x = std::min(width - 1, int((i + 0.5) * width / mask.width));
      int y = std::min(height - 1, int((j + 0.5) * height / mask.height));
      std::size_t k = std::size_t(y) * width + x;
      sum[k] += mask.at(i, j) > 127 ? 1.0 : 0.0;
      count[k] += 1.0;
    }
  ImageGray8 out(width, height);
  for (std::size_t k = 0; k < sum.size(); ++k)
    out.pixels[k] = count[k] > 0.0 && sum[k] > 0.5 * count[k] ? 255 : 0;
  return out;
}

double renderIou(const ImageRGBA& image, const ImageGray8& truth) {
  CHECK(image.width == truth.width && image.height == truth.height);
  std::vector<double> lum = luminance255(image);
  ImageGray8 mask = thresholdMask(lum, image.width, image.height, otsuThreshold(lum));
  return intersectionOverUnion(mask, truth);
}

}  // namespace thinvol::bench
