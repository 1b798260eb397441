#include "Streaming.hpp"

#include <algorithm>
#include <cstdio>

#include "scene/VolumeIO.hpp"

namespace thinvol::app {

void addStreamingOptions(CLI::App& cmd, StreamingOptions& o, bool batch) {
  cmd.add_option("--streaming", o.mode,
                 "Chunked volumes (OME-Zarr, TIFF stacks, raw): stream only the bricks the view "
                 "samples through the GPU brick pool (on), read whole (off), or auto: stream "
                 "remote stores and volumes above 1 GiB or --max-memory")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str()
      ->group("Streaming");
  cmd.add_option("--cache-memory", o.cacheMemory,
                 "Host RAM for decoded chunks of a streamed volume, e.g. 2G (default: a quarter "
                 "of physical memory)")
      ->group("Streaming");
  cmd.add_option("--gpu-memory", o.gpuMemory,
                 "GPU memory for a streamed volume's brick pool, e.g. 1G (default: half the "
                 "device's budget)")
      ->group("Streaming");
  if (batch)
    cmd.add_option("--max-wait", o.maxWait,
                   "Streamed volumes: write what is resident after S seconds instead of waiting "
                   "for full resolution")
        ->check(CLI::NonNegativeNumber)
        ->group("Streaming");
}

namespace {

Result<std::uint64_t> sizeOption(const std::string& name, const std::string& text) {
  if (text.empty()) return std::uint64_t(0);
  auto bytes = parseByteSize(text);
  if (!bytes || *bytes == 0) return badInput(name, "not a size: '" + text + "' (e.g. 2G, 512M)");
  return *bytes;
}

}  // namespace

Result<gpu::StreamerOptions> streamerOptions(const StreamingOptions& o) {
  gpu::StreamerOptions so;
  auto cache = sizeOption("--cache-memory", o.cacheMemory);
  if (!cache) return cache.error();
  auto gpuBytes = sizeOption("--gpu-memory", o.gpuMemory);
  if (!gpuBytes) return gpuBytes.error();
  so.cacheBytes = *cache;
  so.gpuMemory = *gpuBytes;
  return so;
}

gpu::StreamRegion streamRegion(const Shell& shell, const RenderParams& params, bool classical) {
  gpu::StreamRegion r;
  r.shell = &shell;
  r.params = ResidencyParams::forRender(params);
  r.params.offsets = shell.offset;  // the slab offsets move what is sampled
  if (classical) r.box = params.crop;
  return r;
}

gpu::StreamRegion interactiveRegion(const Shell& shell, const RenderParams& classical) {
  gpu::StreamRegion r;
  r.shell = &shell;
  r.params = ResidencyParams::forRender(classical);
  r.params.offsets = shell.offset;
  r.params.gradients = true;
  r.box = classical.crop;
  return r;
}

gpu::StreamerOptions interactiveOptions(gpu::StreamerOptions o) {
  o.uploadBytesPerPump = kInteractiveUploadBytes;
  o.buildSecondsPerPump = kInteractiveBuildSeconds;
  return o;
}

double interactiveBudgetScale(double lastFrameMs) {
  return std::max(1.0, 0.25 * lastFrameMs * 1e-3 / kInteractiveBuildSeconds);
}

std::string streamStatus(const gpu::StreamProgress& p) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "volume %.0f%% resident (%llu of %llu bricks, level %d), %.1f MB/s, %llu chunks pending",
                100.0 * p.residentFraction(), (unsigned long long)p.resident,
                (unsigned long long)p.wanted, p.drawnLevel, p.bytesPerSecond / 1e6,
                (unsigned long long)p.pendingChunks);
  return buf;
}

nlohmann::json streamJson(const gpu::StreamProgress& p) {
  return {{"complete", p.complete()},      {"resident", p.resident},
          {"wanted", p.wanted},            {"drawn_level", p.drawnLevel},
          {"bytes_read", p.bytesRead},     {"pending_chunks", p.pendingChunks},
          {"pool_bytes", p.poolBytes},     {"cache_high_water", p.cacheHighWater}};
}

std::string byteText(std::uint64_t bytes) {
  char buf[32];
  if (bytes >= (std::uint64_t(1) << 30))
    std::snprintf(buf, sizeof buf, "%.2f GiB", double(bytes) / double(1 << 30));
  else
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(bytes) / double(1 << 20));
  return buf;
}

void printStreamPlan(const gpu::RegionPlan& plan, const VolumeSource& source, int brickSize) {
  const std::size_t vb = bytesPerVoxel(source.type());
  const ResidencyStats d = plan.drawn.stats(vb);
  std::fprintf(stderr,
               "streaming %s: level %d, %llu of %llu bricks of %d^3 (%.3f%% of the level, %s)",
               source.name().c_str(), plan.drawnLevel, (unsigned long long)d.bricks,
               (unsigned long long)d.totalBricks, brickSize, 100.0 * d.fraction,
               byteText(d.bytes).c_str());
  if (plan.coarsestLevel != plan.drawnLevel) {
    const ResidencyStats c = plan.coarse.stats(vb);
    std::fprintf(stderr, "; first the coarsest level %d, %llu bricks (%s)", plan.coarsestLevel,
                 (unsigned long long)c.bricks, byteText(c.bytes).c_str());
  }
  std::fprintf(stderr, "; GPU pool %s\n", byteText(plan.poolBytes).c_str());
  if (plan.drawnLevel > 0)
    std::fprintf(stderr,
                 "warning: the view's level-0 bricks do not fit --gpu-memory; drawing level %d\n",
                 plan.drawnLevel);
}

}  // namespace thinvol::app
