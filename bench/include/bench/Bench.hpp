// `thinvol bench` (issue 6): run time against error, the speed ratios, the
// numerical-stability stress test and scaling, measured side by side in one
// run on one device. The results follow the JSON schema:
//
//   {"device", "sweeps": [{scene, mode, step_voxels, preintegrated, ess,
//    gpu_ms, frame_ms, rmse, psnr, iou}], "ratios": {name: value},
//    "stability": {cases, nonfinite, fallbacks: {kind: count},
//    max_dir_err_rad}, "scaling": [...]}
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/Result.hpp"

namespace thinvol::bench {

enum class BenchSize {
  Full,   // every figure at the sizes of docs/performance.md
  Quick,  // `--quick`: < 5 minutes on 2 cores on lavapipe
  Tiny,   // `--tiny` (tests): the smallest sizes that still mean something
};

struct BenchConfig {
  BenchSize size = BenchSize::Full;
  int stressCases = -1;  // -1: 10^4 (full) / 1000 (quick) / 50 (tiny)
  int device = -1;       // Vulkan device index; -1: the best available
  unsigned seed = 1;     // of the stress test's random cases
  // Parts to run, by their names in the report's "seconds" (benchPartNames);
  // empty: all of them.
  std::vector<std::string> parts;
  // The streaming part: the folder of its on-disk OME-Zarr (made there once,
  // reused; empty: no on-disk measurement), the store's codec, and the host
  // cache budget (0: per size, 512 MiB for the full run).
  std::string zarrDir;
  std::string zarrCodec = "blosc-lz4";
  std::uint64_t cacheMemoryBytes = 0;
  // The streaming renders' width (0: per size, 960 for the full run; a GPU
  // takes 1920, the 1920 x 1080-class frame).
  int streamingRenderWidth = 0;
  // --no-gpu-timestamps: the renderer takes none (GPU ratios are then not
  // measured, as on a device without timestamps).
  bool gpuTimestamps = true;
  // One progress line at a time (no newline); may be empty.
  std::function<void(const std::string&)> log;
};

struct BenchReport {
  nlohmann::json json;
  std::string sweepsCsv;  // one row per sweep entry, the schema's keys as columns
};

// "sweeps", "thin_over_plain", ..., "streaming", in the order they run.
const std::vector<std::string>& benchPartNames();

// Runs everything (or config.parts; an unknown name is BadInput). Without a usable Vulkan device
// the GPU figures are left out (the report says why in "gpu_unavailable") and the CPU parts still
// run.
Result<BenchReport> runBench(const BenchConfig& config);

}  // namespace thinvol::bench
