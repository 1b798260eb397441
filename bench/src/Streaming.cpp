// The streaming part: how fast the shell's bricks of a huge volume become
// resident (out-of-core reading, measured): the 10¹²-voxel procedural scroll
// and, with --zarr-dir, an on-disk OME-Zarr of its crop (made once), side by
// side: time to open, the shell's brick set at level 0 and the coarsest
// level, the time until the coarsest level's shell bricks are resident (the
// first image's data) and then all level-0 shell bricks (full resolution),
// read through the ChunkCache's loader threads within --cache-memory; bytes
// delivered against the shell's exact need, the cache's and the process's
// memory high-water; with a device, the first and the full-resolution thin
// view through the GPU brick pool (StreamingRender.cpp).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "BenchContext.hpp"
#include "StreamingSupport.hpp"
#include "scene/ChunkCache.hpp"
#include "scene/ProceduralScroll.hpp"
#include "scene/Residency.hpp"
#include "scene/ZarrWriter.hpp"

namespace thinvol::bench {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The dvr window: the body (20000) faint, the ink (42000) opaque.
constexpr double kTfMin = 18000.0, kTfMax = 45000.0;

struct StreamingSizes {
  ScrollSegment segment;  // the shell: one winding's strip
  glm::ivec3 cropDims{0};
  std::uint64_t cacheBytes = 0;
  int computeChunks = 0;  // level-0 chunks timed for ns/voxel
  // The thin view's width (--fit framing). 960 for the full run: a
  // full-resolution frame of the 2 M-face shell takes ~35 s on lavapipe.
  int renderWidth = 960;
};

StreamingSizes streamingSizesFor(const BenchConfig& c) {
  StreamingSizes s;
  switch (c.size) {
    case BenchSize::Full:  // 16 x 8 mm, 2000 x 500 vertices; a 8 GiB crop
      s.cropDims = glm::ivec3(2048, 2048, 1024);
      s.cacheBytes = std::uint64_t(512) << 20;  // below the level-0 shell set: it evicts
      s.computeChunks = 32;
      break;
    case BenchSize::Quick:
      s.segment.arcLength = 6.0;
      s.segment.height = 3.0;
      s.segment.verticesU = 750;
      s.segment.verticesV = 200;
      s.cropDims = glm::ivec3(1024, 1024, 512);
      s.renderWidth = 480;
      s.cacheBytes = std::uint64_t(512) << 20;
      s.computeChunks = 16;
      break;
    case BenchSize::Tiny:
      s.segment.arcLength = 1.2;
      s.segment.height = 0.6;
      s.segment.verticesU = 150;
      s.segment.verticesV = 40;
      s.cropDims = glm::ivec3(256, 256, 128);
      s.renderWidth = 0;  // compiling the paged pipelines alone takes seconds on lavapipe
      s.cacheBytes = std::uint64_t(64) << 20;
      s.computeChunks = 4;
      break;
  }
  if (c.cacheMemoryBytes > 0) s.cacheBytes = c.cacheMemoryBytes;
  if (c.streamingRenderWidth > 0) s.renderWidth = c.streamingRenderWidth;
  return s;
}

// The wall time of readChunks on the first `count` level-0 shell chunks
// that hold sheet, per voxel computed.
nlohmann::json timeCompute(ProceduralScroll& scroll, const BrickSet& set, int count) {
  std::vector<glm::ivec3> chunks;
  for (std::uint64_t key : set.keys()) {
    const glm::ivec3 b = set.brick(key);
    if (scroll.chunkMayHoldSheet(0, b)) chunks.push_back(b);
    if (int(chunks.size()) == count) break;
  }
  if (chunks.empty()) return nullptr;
  const auto t0 = Clock::now();
  auto data = scroll.readChunks(0, chunks);
  const double s = secondsSince(t0);
  std::size_t present = 0;
  for (auto& d : data) present += d.ok() && d.value().has_value();
  const double voxels = double(chunks.size()) * double(scroll.level(0).chunkVoxels());
  const int threads = scroll.params().threads > 0
                          ? scroll.params().threads
                          : int(std::max(1u, std::thread::hardware_concurrency()));
  return {{"chunks", chunks.size()},
          {"present", present},
          {"voxels", voxels},
          {"seconds", s},
          {"ns_per_voxel", 1e9 * s / voxels},
          {"threads", threads},
          {"ns_per_voxel_per_thread", 1e9 * s * threads / voxels}};
}

nlohmann::json residencyJson(const BrickSet& set, const SourceLevel& level, double seconds) {
  const ResidencyStats st = set.stats(2);
  return {{"dims", {level.dims.x, level.dims.y, level.dims.z}},
          {"bricks", st.bricks},
          {"total_bricks", st.totalBricks},
          {"fraction", st.fraction},
          {"voxels", st.voxels},
          {"bytes", st.bytes},
          {"need_bytes", st.voxels * 2},
          {"fraction_of_volume_bytes",
           double(st.voxels) / double(std::max<std::uint64_t>(level.voxelCount(), 1))},
          {"seconds", seconds}};
}

// Opens nothing: measures one source against the shell.
Result<nlohmann::json> measureSource(BenchContext& ctx, VolumeSource& inner, const Shell& shell,
                                     const StreamingSizes& sizes, const std::string& label) {
  nlohmann::json out;
  const int top = inner.levelCount() - 1;
  ResidencyParams rp;
  auto t0 = Clock::now();
  const BrickSet fine = shellBricks(shell, rp, inner.level(0), 128);
  out["level0"] = residencyJson(fine, inner.level(0), secondsSince(t0));
  t0 = Clock::now();
  const BrickSet coarse = shellBricks(shell, rp, inner.level(top), 128);
  out["coarsest"] = residencyJson(coarse, inner.level(top), secondsSince(t0));
  out["coarsest"]["level"] = top;
  for (int l : {0, top})
    CHECK_MSG(inner.level(l).chunk == glm::min(glm::ivec3(128), inner.level(l).dims),
              "the streaming part reads 128³ chunks as bricks");

  if (auto* scroll = dynamic_cast<ProceduralScroll*>(&inner))
    out["compute"] = timeCompute(*scroll, fine, sizes.computeChunks);

  CountingSource source(inner);
  resetPeakRss();
  const std::uint64_t rssBefore = processMemory().rssBytes;
  {
    ChunkCache cache(source, sizes.cacheBytes, 2);
    std::vector<ChunkRequest> wanted;
    for (std::uint64_t k : coarse.keys()) wanted.push_back({{top, coarse.brick(k)}, 0});
    const std::size_t coarseCount = wanted.size();
    t0 = Clock::now();
    cache.request(wanted);
    if (!cache.waitIdle(3600.0)) return Error{ErrorCode::Internal, label, "loading timed out"};
    if (auto e = cache.loaderError()) return *e;
    const double first = secondsSince(t0);
    const CountingSource::Counts afterFirst = source.counts();
    for (std::uint64_t k : fine.keys()) wanted.push_back({{0, fine.brick(k)}, 2});
    cache.request(wanted);
    if (!cache.waitIdle(3600.0)) return Error{ErrorCode::Internal, label, "loading timed out"};
    if (auto e = cache.loaderError()) return *e;
    const double full = secondsSince(t0);
    const CountingSource::Counts all = source.counts();
    const ChunkCacheStats cs = cache.stats();
    const std::uint64_t chunkBytes0 = inner.level(0).chunkVoxels() * 2;
    out["first_image"] = {{"level", top},
                          {"bricks", coarseCount},
                          {"seconds", first},
                          {"chunks_read", afterFirst.chunks},
                          {"chunks_with_data", afterFirst.present},
                          {"bytes_read", afterFirst.bytes},
                          {"need_bytes", coarse.stats(2).voxels * 2}};
    const std::uint64_t fineBytes = all.bytes - afterFirst.bytes;
    out["full_resolution"] = {
        {"level", 0},
        {"bricks", fine.size()},
        {"seconds", full},
        {"seconds_after_first", full - first},
        {"chunks_read", all.chunks - afterFirst.chunks},
        {"chunks_with_data", all.present - afterFirst.present},
        {"bytes_read", fineBytes},
        {"need_bytes", fine.stats(2).voxels * 2},
        {"bytes_read_over_need",
         double(fineBytes) / double(std::max<std::uint64_t>(fine.stats(2).voxels * 2, 1))},
        {"chunk_bytes", chunkBytes0},
        {"voxels_per_second", double(all.chunks - afterFirst.chunks) *
                                  double(inner.level(0).chunkVoxels()) /
                                  std::max(full - first, 1e-9)}};
    out["cache"] = {{"budget_bytes", sizes.cacheBytes},   {"high_water_bytes", cs.highWaterBytes},
                    {"resident_bytes", cs.residentBytes}, {"evictions", cs.evictions},
                    {"chunks_read", cs.chunksRead},       {"loader_threads", 2}};
    out["disk_keys"] = nlohmann::json::array();  // filled by the caller for stores
    char line[240];
    std::snprintf(line, sizeof line,
                  "streaming %s: first image data (level %d, %zu bricks) %.3f s; full resolution "
                  "(%zu bricks, %.0f MiB) %.2f s; cache high-water %.0f MiB",
                  label.c_str(), top, coarseCount, first, fine.size(),
                  double(fineBytes) / 1048576.0, full, double(cs.highWaterBytes) / 1048576.0);
    ctx.log(line);
  }
  const ProcessMemory mem = processMemory();
  out["rss"] = {{"before_bytes", rssBefore},
                {"peak_bytes", mem.peakBytes},
                {"after_bytes", mem.rssBytes},
                {"peak_reset", mem.peakWasReset},
                {"peak_over_before_bytes", double(mem.peakBytes) - double(rssBefore)},
                {"note", "VmHWM of the whole process, reset (clear_refs 5) before the reads"}};
  return out;
}

Result<nlohmann::json> runProcedural(BenchContext& ctx, const StreamingSizes& sizes) {
  nlohmann::json out;
  auto t0 = Clock::now();
  auto scroll = makeProceduralScroll(ProceduralScrollParams::huge());
  out["open_ms"] = 1e3 * secondsSince(t0);
  const SourceLevel& l0 = scroll->level(0);
  out["dims"] = {l0.dims.x, l0.dims.y, l0.dims.z};
  out["voxels"] = double(l0.voxelCount());
  out["bytes"] = double(l0.voxelCount()) * 2.0;
  out["levels"] = scroll->levelCount();
  out["spacing_mm"] = l0.spacing.x;

  t0 = Clock::now();
  MeshPair mesh = scroll->segmentMesh(sizes.segment);
  const double reach = 32.0 * l0.spacing.x;  // the shell ±32 voxels
  Shell shell = Shell::build(std::move(mesh), reach, reach);
  out["shell"] = {{"vertices", shell.vertexCount()},
                  {"faces", shell.mesh.faces.size()},
                  {"arc_length_mm", sizes.segment.arcLength},
                  {"height_mm", sizes.segment.height},
                  {"front_back_voxels", 32},
                  {"build_seconds", secondsSince(t0)}};
  char line[160];
  std::snprintf(line, sizeof line,
                "streaming procedural: opened %.3g voxels in %.3f ms; shell of %zu vertices",
                out["voxels"].get<double>(), out["open_ms"].get<double>(), shell.vertexCount());
  ctx.log(line);
  auto m = measureSource(ctx, *scroll, shell, sizes, "procedural");
  if (!m) return m.error();
  out.update(*m);
  if (ctx.gpu && sizes.renderWidth > 0) {
    auto img =
        renderStreamed(ctx, *scroll, shell, sizes.cacheBytes, sizes.renderWidth, kTfMin, kTfMax);
    if (!img) return img.error();
    out["render"] = std::move(*img);
  }
  return out;
}

Result<nlohmann::json> runZarr(BenchContext& ctx, const StreamingSizes& sizes) {
  nlohmann::json out;
  auto codec = parseZarrCodec(ctx.config.zarrCodec);
  if (!codec) return badInput("--zarr-codec", "unknown codec " + ctx.config.zarrCodec);
  auto scroll = makeProceduralScroll(ProceduralScrollParams::huge());
  ProceduralScrollParams cp = ProceduralScrollParams::huge();
  cp.cropLo = scroll->cropAround(sizes.segment, sizes.cropDims);
  cp.dims = sizes.cropDims;
  const glm::ivec3 d = cp.dims;
  const fs::path dir(ctx.config.zarrDir);
  const std::string base = "procedural-scroll-" + std::to_string(d.x) + "x" + std::to_string(d.y) +
                           "x" + std::to_string(d.z) + "+" + std::to_string(cp.cropLo.x) + "," +
                           std::to_string(cp.cropLo.y) + "," + std::to_string(cp.cropLo.z) + "-" +
                           std::string(toString(*codec)) + ".zarr";
  const fs::path store = dir / base;
  out["path"] = store.string();
  out["crop_lo"] = {cp.cropLo.x, cp.cropLo.y, cp.cropLo.z};
  out["dims"] = {d.x, d.y, d.z};
  out["bytes"] = double(d.x) * d.y * d.z * 2.0;
  out["codec"] = std::string(toString(*codec));
  std::error_code ec;
  if (!fs::exists(store / ".zgroup", ec)) {
    fs::create_directories(dir, ec);
    const fs::path tmp = dir / (base + ".partial");
    fs::remove_all(tmp, ec);
    ProceduralScroll crop(cp);
    ZarrWriteOptions wo;
    wo.chunk = 128;
    wo.codec = *codec;
    ctx.log("streaming zarr: writing " + store.string() + " ...");
    int lastTenth = -1;
    auto t0 = Clock::now();
    auto stats = writeOmeZarr(crop, tmp, wo, [&](double f) {
      if (int(f * 10) != lastTenth) {
        lastTenth = int(f * 10);
        char line[80];
        std::snprintf(line, sizeof line, "streaming zarr: %d %% (%.0f s)", lastTenth * 10,
                      secondsSince(t0));
        ctx.log(line);
      }
    });
    if (!stats) return stats.error();
    fs::rename(tmp, store, ec);
    if (ec) return ioError(store.string(), "cannot rename the new store: " + ec.message());
    out["created"] = true;
    out["create_seconds"] = secondsSince(t0);
    out["chunks_written"] = stats->chunksWritten;
    out["chunks_skipped"] = stats->chunksSkipped;
    out["bytes_written"] = stats->bytesWritten;
  } else {
    out["created"] = false;
  }
  out["store_bytes_on_disk"] = directoryBytes(store);
  auto t0 = Clock::now();
  auto opened = openVolumeSource(store.string());
  if (!opened) return opened.error();
  out["open_ms"] = 1e3 * secondsSince(t0);
  out["format"] = (*opened)->format();
  out["levels"] = (*opened)->levelCount();
  out["page_cache"] = "not dropped: a store made or read before is served from RAM";

  {
    // The store holds the crop's voxels: one level-0 chunk at the segment's
    // middle, read from both.
    ProceduralScroll crop(cp);
    glm::dvec3 lo, hi;
    scroll->segmentBounds(sizes.segment, lo, hi);
    const glm::ivec3 c =
        glm::clamp(glm::ivec3((0.5 * (lo + hi) - crop.level(0).origin) / cp.spacing) / 128,
                   glm::ivec3(0), crop.level(0).chunkCount() - 1);
    const glm::ivec3 one[] = {c};
    auto a = crop.readChunks(0, one);
    auto b = (*opened)->readChunks(0, one);
    if (!b[0].ok()) return b[0].error();
    out["matches_source"] = a[0].ok() && a[0].value().has_value() == b[0].value().has_value() &&
                            (!a[0].value() || *a[0].value() == *b[0].value());
  }
  MeshPair mesh = scroll->segmentMesh(sizes.segment);
  const double reach = 32.0 * cp.spacing;
  Shell shell = Shell::build(std::move(mesh), reach, reach);
  auto m = measureSource(ctx, **opened, shell, sizes, "zarr");
  if (!m) return m.error();
  out.update(*m);
  if (ctx.gpu && sizes.renderWidth > 0) {
    auto img =
        renderStreamed(ctx, **opened, shell, sizes.cacheBytes, sizes.renderWidth, kTfMin, kTfMax);
    if (!img) return img.error();
    out["render"] = std::move(*img);
  }
  // The compressed bytes of the chunk files the shell's bricks name.
  for (const char* part : {"level0", "coarsest"}) {
    const int level = part == std::string("level0") ? 0 : (*opened)->levelCount() - 1;
    const BrickSet set = shellBricks(shell, ResidencyParams{}, (*opened)->level(level), 128);
    std::uint64_t bytes = 0, files = 0;
    for (std::uint64_t k : set.keys()) {
      const glm::ivec3 b = set.brick(k);
      const fs::path f = store / std::to_string(level) / std::to_string(b.z) / std::to_string(b.y) /
                         std::to_string(b.x);
      auto size = fs::file_size(f, ec);
      if (!ec) {
        bytes += size;
        ++files;
      }
    }
    out[part]["chunk_files"] = files;
    out[part]["file_bytes"] = bytes;
  }
  out.erase("disk_keys");
  return out;
}

}  // namespace

Result<void> runStreaming(BenchContext& ctx, nlohmann::json& out) {
  const StreamingSizes sizes = streamingSizesFor(ctx.config);
  nlohmann::json& s = out["streaming"];
  auto procedural = runProcedural(ctx, sizes);
  if (!procedural) return procedural.error();
  procedural->erase("disk_keys");
  s["procedural"] = std::move(*procedural);
  if (ctx.config.zarrDir.empty()) {
    s["zarr_skipped"] = "no --zarr-dir (the on-disk store is made by the bench only when asked)";
  } else {
    auto zarr = runZarr(ctx, sizes);
    if (!zarr) return zarr.error();
    s["zarr"] = std::move(*zarr);
  }
  s["render"] = !ctx.gpu                 ? "not measured: no Vulkan device; data-ready times only"
                : sizes.renderWidth == 0 ? "not measured in --tiny: data-ready times only"
                                         : "through the GPU brick pool (renderer PagedVolume): "
                                           "procedural.render, zarr.render";
  out["ratios"]["streaming_first_data_s"] = s["procedural"]["first_image"]["seconds"];
  out["ratios"]["streaming_full_data_s"] = s["procedural"]["full_resolution"]["seconds"];
  return {};
}

}  // namespace thinvol::bench
