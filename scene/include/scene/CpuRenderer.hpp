// The double-precision CPU reference renderer (the oracle for the GPU): the
// thin view through M_flat (paper Sect. 3, Eq. (8)) and the classical view of
// the whole volume, modes dvr / iso / iso-distance / mip. Threads over rows.
#pragma once

#include <functional>

#include "scene/Camera.hpp"
#include "scene/Image.hpp"
#include "scene/RenderParams.hpp"
#include "scene/Shell.hpp"
#include "scene/Volume.hpp"

namespace thinvol {

struct CpuRenderStats {
  std::uint64_t raysHit = 0;    // pixels whose ray met M_flat (thin) / the box (classical)
  std::uint64_t samples = 0;    // volume samples taken
  std::uint64_t nonFinite = 0;  // pixels that would have been NaN/Inf (set to 0); must stay 0
  FallbackCounts fallbacks;     // per-fragment frame fallbacks
};

struct CpuRenderOptions {
  int threads = 0;  // 0: hardware concurrency
  // Called with the finished fraction of rows, from the rendering threads
  // (serialised); may be empty.
  std::function<void(double)> progress;
};

ImageRGBA renderThinCpu(const Volume& volume, const Shell& shell, const Camera& camera,
                        const RenderParams& params, const CpuRenderOptions& options = {},
                        CpuRenderStats* stats = nullptr);

// shell may be null (no surface drawn).
ImageRGBA renderClassicalCpu(const Volume& volume, const Shell* shell, const Camera& camera,
                             const RenderParams& params, const CpuRenderOptions& options = {},
                             CpuRenderStats* stats = nullptr);

}  // namespace thinvol
