// Export for scroll tools (issue 7): the "surface volume" that Volume
// Cartographer, VC3D and khartes read and ink detection runs on: N 16-bit
// layers sampled along the transformed orthogonal rays of the thin view,
// over the `--fit` view of M_flat, plus the rendered flat image.
#pragma once

#include <atomic>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "scene/Camera.hpp"
#include "scene/Image.hpp"
#include "scene/RenderParams.hpp"
#include "scene/Result.hpp"
#include "scene/Shell.hpp"
#include "scene/Volume.hpp"

namespace thinvol {

// Layer k of N samples t_k = -front + k (front + back) / (N - 1), k = 0..N-1
// (both ends included; N = 1: t = 0, the surface itself), along
// r = C_p (0, 0, -1), the transformed orthogonal ray of Eq. (7): layer 0 is
// the front end (the +n side, towards the viewer), layer N-1 the back end.
// front/back are the shell's per-vertex values interpolated at the fragment.
inline double layerOffset(int k, int layers, double front, double back) {
  return layers <= 1 ? 0.0 : -front + double(k) * (front + back) / double(layers - 1);
}

// How a sampled value becomes a uint16 layer value: uint8 and uint16
// volumes keep their raw values (trilinear samples rounded); int16 and
// float32 volumes map their value range [min, max] linearly onto 0..65535.
// Samples outside the box spanned by the voxel centres (where the renderer
// clips its segments) and non-finite samples (missing data) are 0.
struct LayerValueMap {
  double offset = 0.0, scale = 1.0;  // stored = round(clamp((v - offset) * scale))
  static LayerValueMap forVolume(const Volume& volume);
  double apply(double v) const;  // clamped to [0, 65535], not yet rounded
};

struct SurfaceVolume {
  Volume layers;      // uint16, dims (W, H, N); row 0 of each layer at the top (max y)
  ImageGray8 mask;    // W x H: 255 where the pixel's ray meets M_flat
  LayerValueMap map;  // how values were stored
};

struct LayerExportOptions {
  int layers = 0;                        // N >= 1
  int width = 0, height = 0;             // height 0: from M_flat's aspect (Camera::fitHeight)
  int threads = 0;                       // 0: hardware concurrency
  std::function<void(double)> progress;  // finished fraction of rows; may be empty
  // Set (e.g. by SIGINT): the remaining rows are skipped and
  // exportSurfaceVolume fails with "interrupted" before writing anything.
  const std::atomic<bool>* cancel = nullptr;
};

// The `--fit` camera of M_flat at the options' size.
Camera layerCamera(const Shell& shell, const LayerExportOptions& options);

// Per pixel of the `--fit` view: the M_flat fragment (face, barycentrics) as
// in the CPU renderer's thin view, p and C_p from M_curv, then N trilinear
// samples (Volume::samplePhysical) along r = C_p (0, 0, -1).
SurfaceVolume sampleSurfaceVolume(const Volume& volume, const Shell& shell,
                                  const LayerExportOptions& options);

struct LayerExportFiles {
  int width = 0, height = 0, layers = 0;
  std::filesystem::path layerFolder, render, mask;
};

// The numbered layer files (00.tif, 01.tif, ...) of an earlier export in
// folder, removed (other files stay).
void removeLayerFiles(const std::filesystem::path& folder);

// Writes into dir (created if missing), each file atomically:
//   layers/00.tif .. layers/NN.tif  one 16-bit greyscale TIFF per layer
//                                   (names zero-padded to at least 2 digits,
//                                   Volume Cartographer's layout)
//   mask.png                        255 where M_flat covers the pixel
//   render.png                      the thin view (renderThinCpu, same camera)
Result<LayerExportFiles> exportSurfaceVolume(const Volume& volume, const Shell& shell,
                                             const RenderParams& params,
                                             const LayerExportOptions& options,
                                             const std::filesystem::path& dir);

}  // namespace thinvol
