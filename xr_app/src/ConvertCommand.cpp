// thinvol convert: any volume thinvol reads into a chunked OME-Zarr store
// (Zarr v2 + NGFF 0.4 or Zarr v3 + NGFF 0.5), with a multiscale pyramid.
// The store is written into a temporary sibling folder and renamed to OUT
// only when complete, so a failed or interrupted convert leaves no half store.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "Commands.hpp"
#include "Progress.hpp"
#include "StopSignals.hpp"
#include "scene/VolumeIO.hpp"
#include "scene/VolumeSource.hpp"
#include "scene/ZarrWriter.hpp"

namespace thinvol::app {

namespace {

namespace fs = std::filesystem;

Result<std::unique_ptr<VolumeSource>> openInput(const std::string& in, const std::vector<int>& dims,
                                                const std::string& type,
                                                const std::vector<double>& spacing) {
  if (dims.empty() && type.empty()) return openVolumeSource(in);
  if (dims.size() != 3 || type.empty())
    return badInput("--dims", "a raw volume needs --dims X,Y,Z and --type");
  RawVolumeSpec raw;
  raw.dims = glm::ivec3(dims[0], dims[1], dims[2]);
  raw.type = type == "uint8"    ? VoxelType::U8
             : type == "int16"  ? VoxelType::I16
             : type == "uint16" ? VoxelType::U16
                                : VoxelType::F32;
  if (spacing.size() == 3) raw.spacing = glm::dvec3(spacing[0], spacing[1], spacing[2]);
  VolumeLoadOptions load;
  load.raw = raw;
  auto volume = loadVolume(in, load);
  if (!volume.ok()) return volume.error();
  return makeMemorySource(std::move(volume).value(), glm::ivec3(64), in);
}

}  // namespace

CommandRun addConvertCommand(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::string in, out, codec = "blosc-lz4";
    int chunk = 128, levels = 0, zarr = 2, shards = 0, threads = 0;
    bool force = false;
    std::vector<int> dims;
    std::string type;
    std::vector<double> spacing;
    std::string maxMemory;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "convert", "Write a volume as a chunked OME-Zarr store with a multiscale pyramid");
  cmd->add_option("IN", o->in,
                  "Volume: OME-Zarr, TIFF stack, NRRD, NIfTI, MetaImage, DICOM folder, raw")
      ->required();
  cmd->add_option("-o,--out", o->out, "Output store folder (OUT.zarr)")->required();
  cmd->add_option("--chunk", o->chunk, "Chunk edge in voxels")
      ->check(CLI::Range(1, 512))
      ->capture_default_str();
  cmd->add_option("--levels", o->levels,
                  "Pyramid levels (default: halve until the largest dimension fits one chunk)")
      ->check(CLI::Range(1, 32));
  cmd->add_option("--codec", o->codec, "Chunk compression")
      ->check(CLI::IsMember({"none", "blosc-lz4", "blosc-zstd", "zstd"}))
      ->capture_default_str();
  cmd->add_option("--zarr", o->zarr, "2: Zarr v2 + OME-NGFF 0.4; 3: Zarr v3 + OME-NGFF 0.5")
      ->check(CLI::IsMember({2, 3}))
      ->capture_default_str();
  cmd->add_option("--shards", o->shards, "Zarr v3: shards of N x N x N chunks (0: none)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Encoding threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  cmd->add_flag("--force", o->force, "Replace OUT if it exists");
  cmd->add_option("--max-memory", o->maxMemory,
                  "Memory for the writer's buffers, e.g. 4G (default: half of physical memory); "
                  "slices too large for it are written in tiles");
  cmd->add_option("--dims", o->dims, "Raw volume: dimensions X,Y,Z")
      ->expected(3)
      ->delimiter(',')
      ->group("Raw volume");
  cmd->add_option("--type", o->type, "Raw volume: voxel type")
      ->check(CLI::IsMember({"uint8", "int16", "uint16", "float32"}))
      ->group("Raw volume");
  cmd->add_option("--spacing", o->spacing, "Raw volume: voxel spacing X,Y,Z in mm")
      ->expected(3)
      ->delimiter(',')
      ->group("Raw volume");

  return [o, &g]() -> Result<int> {
    const fs::path out = normalOut(o->out);
    if (o->shards > 0 && o->zarr != 3) return badInput("--shards", "needs --zarr 3");
    std::error_code ec;
    if (fs::symlink_status(out, ec).type() != fs::file_type::not_found && !o->force)
      return badInput(out.string(), "exists (use --force to replace it)");
    if (fs::weakly_canonical(out, ec) == fs::weakly_canonical(fs::path(o->in), ec))
      return badInput(out.string(), "is the input; write the store elsewhere");

    auto t0 = std::chrono::steady_clock::now();
    auto src = openInput(o->in, o->dims, o->type, o->spacing);
    if (!src.ok()) return src.error();
    const double openSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    ZarrWriteOptions wo;
    wo.chunk = o->chunk;
    wo.levels = o->levels;
    wo.codec = *parseZarrCodec(o->codec);
    wo.zarrFormat = o->zarr;
    wo.shards = o->shards;
    wo.threads = o->threads;
    wo.name = fs::path(o->in).filename().string();
    wo.cancel = &stopRequested();
    if (!o->maxMemory.empty()) {
      auto bytes = parseByteSize(o->maxMemory);
      if (!bytes || *bytes == 0)
        return badInput("--max-memory", "not a size: '" + o->maxMemory + "' (e.g. 4G, 512M)");
      wo.memoryBudget = *bytes;
    }

    const fs::path tmp = sibling(out, ".tmp-");
    fs::remove_all(tmp, ec);
    Result<ZarrWriteStats> stats = Error{};
    {
      StopSignals signals;
      Progress progress("convert", g.quiet);
      stats = writeOmeZarr(**src, tmp, wo, [&](double f) { progress.update(f); });
      progress.finish();
    }
    if (!stats.ok()) {
      fs::remove_all(tmp, ec);
      if (stopRequested()) {
        std::fprintf(stderr, "error: %s: interrupted; nothing was written\n", out.string().c_str());
        return 130;
      }
      return stats.error();
    }
    if (auto moved = moveIntoPlace(tmp, out); !moved.ok()) {
      fs::remove_all(tmp, ec);
      return moved.error();
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!g.quiet)
      for (const auto& note : stats->notes) std::fprintf(stderr, "note: %s\n", note.c_str());
    const glm::ivec3 d = stats->levels.front().dims;
    const std::string shards =
        stats->shardsWritten ? ", " + std::to_string(stats->shardsWritten) + " shards" : "";
    std::printf(
        "convert: %s -> %s: %dx%dx%d %s, zarr v%d %s, %zu levels, %llu chunks written, %llu "
        "skipped (all fill)%s, %.1f MiB in %.2f s (opening %.2f s), %.1f MB/s of voxels%s\n",
        o->in.c_str(), out.string().c_str(), d.x, d.y, d.z,
        std::string(toString((*src)->type())).c_str(), o->zarr, o->codec.c_str(),
        stats->levels.size(), static_cast<unsigned long long>(stats->chunksWritten),
        static_cast<unsigned long long>(stats->chunksSkipped), shards.c_str(),
        double(stats->bytesWritten) / (1024.0 * 1024.0), seconds, openSeconds,
        seconds > 0 ? double(stats->bytesRead) / 1e6 / seconds : 0.0,
        stats->tiled ? ", written in tiles (the slices exceed --max-memory)" : "");
    return 0;
  };
}

}  // namespace thinvol::app
