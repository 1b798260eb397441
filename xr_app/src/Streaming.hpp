// Streaming a chunked volume through the GPU brick pool (renderer's
// VolumeStreamer): the options render, desktop and xr share, the streamer's
// settings from them, and the lines printed before anything is read.
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "SceneInputs.hpp"
#include "renderer/VolumeStreamer.hpp"
#include "scene/RenderParams.hpp"

namespace thinvol::app {

struct StreamingOptions {
  std::string mode = "auto";  // --streaming auto|on|off
  std::string cacheMemory;    // --cache-memory SIZE (default: a quarter of RAM)
  std::string gpuMemory;      // --gpu-memory SIZE (default: half the device's budget)
  double maxWait = -1.0;      // render --max-wait S (< 0: wait for full resolution)
};

// batch: render's --max-wait too.
void addStreamingOptions(CLI::App& cmd, StreamingOptions& o, bool batch);

// The streamer's settings: the cache and pool budgets.
Result<gpu::StreamerOptions> streamerOptions(const StreamingOptions& o);

// What the views sample: the shell's set for the params' mode (and the
// crop box of a classical view).
gpu::StreamRegion streamRegion(const Shell& shell, const RenderParams& params, bool classical);

// Desktop and XR: the region for every mode and the classical view's crop
// box (gradients always: switching modes streams nothing new).
gpu::StreamRegion interactiveRegion(const Shell& shell, const RenderParams& classical);
// Voxel bytes a frame of the desktop or XR builds and uploads at most, and
// the time it spends building them (then the frame goes on).
constexpr VkDeviceSize kInteractiveUploadBytes = VkDeviceSize(16) << 20;
constexpr double kInteractiveBuildSeconds = 0.004;
// The streamer's settings for a frame loop (desktop, XR).
gpu::StreamerOptions interactiveOptions(gpu::StreamerOptions o);
// A frame loop's pump budget scale: a quarter of the last frame's time for
// building bricks, at least kInteractiveBuildSeconds (slow frames, e.g. on
// a CPU rasteriser, then take many bricks each instead of a few).
double interactiveBudgetScale(double lastFrameMs);
// "volume 73% resident (1234 of 1690 bricks), 45.2 MB/s, 120 chunks pending".
std::string streamStatus(const gpu::StreamProgress& p);
nlohmann::json streamJson(const gpu::StreamProgress& p);

// "12.3 MiB", "1.20 GiB".
std::string byteText(std::uint64_t bytes);

// The plan before reading: the level drawn, its bricks and bytes, the
// coarsest level's (stderr).
void printStreamPlan(const gpu::RegionPlan& plan, const VolumeSource& source, int brickSize);

}  // namespace thinvol::app
