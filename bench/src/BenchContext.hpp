// What every part of the bench shares: the sizes of this run, the renderer
// (null without a device) and the progress log; plus the timing helper and
// the scene builders the parts have in common.
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/Bench.hpp"
#include "renderer/Renderer.hpp"
#include "scene/Camera.hpp"
#include "scene/Image.hpp"
#include "scene/Mesh.hpp"
#include "scene/Phantoms.hpp"
#include "scene/RenderParams.hpp"
#include "scene/Shell.hpp"
#include "scene/Volume.hpp"

namespace thinvol::bench {

// Sizes of one run (per BenchSize; see sizesFor).
struct BenchSizes {
  std::vector<std::string> phantoms;  // swept phantoms
  std::vector<RenderMode> modes;      // swept modes
  int sweepPixels = 0;                // pixels of a sweep image (the --fit aspect of each phantom)
  // ESS on at every step (else only at 0.5 voxel: the image is the same
  // either way, only the time differs).
  bool essEveryStep = true;
  bool preintegratedExtraSteps = true;  // pre-integrated dvr also at 4 and 8 voxels
  int warmup = 0;                       // renders before timing
  int repeats = 0;                      // timed renders (the median is reported)
  int scalingRepeats = 0;               // timed renders per scaling point
  int stressCases = 0;                  // stability cases
  int stressGpuEvery = 1;  // GPU-render every n-th case (all cases go through frames and the CPU)
  std::vector<int> imageSides;   // scaling: image side in pixels
  std::vector<int> volumeSides;  // scaling: volume side in voxels
  std::vector<int> meshFaces;    // scaling: faces of the sheet
  double table1MaxBytes = 0.0;   // Table 1 scenes up to this volume size
  int table1Side = 0;            // Table 1 image side
};
BenchSizes sizesFor(const BenchConfig& config);

struct BenchContext {
  BenchConfig config;
  BenchSizes sizes;
  gpu::Renderer* gpu = nullptr;  // null: no usable device
  void log(const std::string& line) const {
    if (config.log) config.log(line);
  }
};

// A render repeated after a warm-up: medians of the GPU timestamp time and of
// the wall time of the whole call (upload of uniforms, submit, wait, readback).
struct Timing {
  double gpuMs = -1.0, frameMs = -1.0;  // -1: not measured (gpuMs: no GPU timestamps)
  ImageRGBA image;  // of the last run
};

// a / b of two GPU times, or nothing when either was not measured (a device
// without timestamps reports -1; -1 / -1 is no speed ratio of 1).
std::optional<double> gpuRatio(double a, double b);
// out["ratios"][name] = the ratio, or out["ratios_not_measured"][name] says
// why not; the ratio as text for the log ("not measured" without one).
std::string putGpuRatio(nlohmann::json& out, const char* name, std::optional<double> ratio);
using GpuRender = std::function<Result<ImageRGBA>(gpu::GpuRenderStats*)>;
// The renderer's last frame is forgotten before each render (it would reuse
// an unchanged frame's image instead of rendering it).
Result<Timing> timeRender(gpu::Renderer& renderer, const GpuRender& render, int warmup,
                          int repeats);
// Two renders timed alternately (for a ratio measured side by side).
Result<std::pair<Timing, Timing>> timeRenderPair(gpu::Renderer& renderer, const GpuRender& a,
                                                 const GpuRender& b, int warmup, int repeats);
// Several renders timed in rounds (a, b, c, a, b, c, ...; ratios of any two
// measured side by side).
Result<std::vector<Timing>> timeRenderRounds(gpu::Renderer& renderer,
                                             std::span<const GpuRender> renders, int warmup,
                                             int repeats);

double median(std::vector<double> v);

// PSNR in dB for an RMSE in 8-bit units; null for a zero RMSE.
nlohmann::json psnrOf(double rmse);

// An orthographic --fit camera on M_flat's box with about `pixels` pixels.
Camera fitCameraForPixels(const MeshPair& mesh, int pixels);
// `thinvol render --context`'s default camera on a volume (40° perspective).
Camera contextCamera(const Volume& volume, int width, int height);

// A regular nx × ny grid sheet (2 nx ny faces) over [0, w] × [0, h] in M_flat;
// M_curv = curved(u, v) with (u, v) the flat position.
MeshPair gridSheet(int nx, int ny, double w, double h,
                   const std::function<glm::dvec3(double, double)>& curved);
// Grid cells for about `faces` faces over a w × h sheet (square cells).
void gridForFaces(int faces, double w, double h, int& nx, int& ny);

// The synthetic sheet's z (voxels = mm) at flat x = u in a volume of dims.
double sheetHeight(glm::ivec3 dims, double u);
// A synthetic u8 volume of dims voxels, 1 mm spacing, origin 0: a thin dense
// wavy sheet at sheetHeight, with fibres and ink-like marks, over a
// faint background; what the scaling and Table 1 scenes render.
Volume syntheticSheetVolume(glm::ivec3 dims);

// The truth mask box-filtered to an image's size (the --fit framing).
ImageGray8 downsampleMask(const ImageGray8& mask, int width, int height);
// IoU of the render's Otsu mask (luminance) against a mask of its size.
double renderIou(const ImageRGBA& image, const ImageGray8& truth);

// Parts of the bench (each fills its own key of the report).
// A phantom with its shell (at the phantom's ray lengths), both set on
// the renderer: the scene most ratio parts time.
struct GpuScene {
  Phantom phantom;
  Shell shell;
};
Result<GpuScene> loadGpuScene(gpu::Renderer& renderer, std::string_view phantom);

Result<void> runSweeps(BenchContext& ctx, nlohmann::json& out, std::string& csv);
Result<void> runPlainRatio(BenchContext& ctx, nlohmann::json& out);
Result<void> runViewsRatios(BenchContext& ctx, nlohmann::json& out);
Result<void> runExternalRatios(BenchContext& ctx, nlohmann::json& out);
Result<void> runMiniatureRatios(BenchContext& ctx, nlohmann::json& out);
Result<void> runContextEss(BenchContext& ctx, nlohmann::json& out);
Result<void> runStability(BenchContext& ctx, nlohmann::json& out);
Result<void> runScaling(BenchContext& ctx, nlohmann::json& out);
Result<void> runStreaming(BenchContext& ctx, nlohmann::json& out);

}  // namespace thinvol::bench
