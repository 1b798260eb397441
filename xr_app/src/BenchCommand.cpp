// thinvol bench: run time against error, the speed ratios, the stability
// stress test and scaling (issue 6), measured side by side in one run by the
// bench library (bench/); this file only parses options and writes files.
#include <cstdint>
#include <cstdio>
#include <string>

#include "Commands.hpp"
#include "bench/Bench.hpp"
#include "scene/AtomicFile.hpp"

namespace thinvol::app {

CommandRun addBenchCommand(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    bool quick = false, tiny = false;
    int cases = -1, device = -1;
    unsigned seed = 1;
    std::string json, csv;
    std::vector<std::string> parts;
    std::string zarrDir, zarrCodec = "blosc-lz4";
    std::uint64_t cacheMemoryMiB = 0;
    int renderWidth = 0;
    bool noGpuTimestamps = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "Benchmarks: run time against error, speed ratios, stability stress, scaling");
  cmd->add_flag("--quick", o->quick, "Smaller images and fewer cases (< 5 minutes on 2 cores)");
  cmd->add_option("--json", o->json, "Write the results as JSON")->required();
  cmd->add_option("--csv", o->csv, "Also write the run-time-against-error sweeps as CSV");
  cmd->add_flag("--tiny", o->tiny, "Test sizes: the smallest images and scenes (for tests)");
  cmd->add_option("--cases", o->cases, "Stability stress cases (default 10000, --quick 1000)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", o->seed, "Seed of the stability stress test's random cases");
  cmd->add_option("--device", o->device,
                  "Vulkan device index (default: a discrete GPU, else integrated, else CPU)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--part", o->parts,
                  "Run only these parts (comma-separated): sweeps, thin_over_plain, views, "
                  "external, miniature, ess_context, stability, scaling, brush, streaming")
      ->delimiter(',');
  cmd->add_option("--zarr-dir", o->zarrDir,
                  "streaming: measure an on-disk OME-Zarr of the procedural scroll's crop, made "
                  "in this folder once (8 GiB for the full run) and reused");
  cmd->add_option("--zarr-codec", o->zarrCodec,
                  "streaming: the store's codec (none, blosc-lz4, "
                  "blosc-zstd, zstd)");
  cmd->add_option("--cache-memory", o->cacheMemoryMiB,
                  "streaming: host chunk cache budget in MiB (default 512; --tiny 64)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--render-width", o->renderWidth,
                  "streaming: the rendered images' width (default 960, --quick 480; the height "
                  "follows the shell's aspect)")
      ->check(CLI::Range(16, 8192));
  cmd->add_flag("--no-gpu-timestamps", o->noGpuTimestamps,
                "Take no GPU timestamps (as a device without them): the GPU-time ratios are "
                "then listed as not measured");
  return [o, &g]() -> Result<int> {
    if (o->quick && o->tiny) return badInput("--tiny", "cannot be combined with --quick");
    bench::BenchConfig c;
    c.size = o->tiny    ? bench::BenchSize::Tiny
             : o->quick ? bench::BenchSize::Quick
                        : bench::BenchSize::Full;
    c.stressCases = o->cases;
    c.device = o->device;
    c.seed = o->seed;
    c.parts = o->parts;
    c.zarrDir = o->zarrDir;
    c.zarrCodec = o->zarrCodec;
    c.cacheMemoryBytes = o->cacheMemoryMiB << 20;
    c.streamingRenderWidth = o->renderWidth;
    c.gpuTimestamps = !o->noGpuTimestamps;
    if (!g.quiet)
      c.log = [](const std::string& line) { std::fprintf(stderr, "bench: %s\n", line.c_str()); };
    auto report = bench::runBench(c);
    if (!report) return report.error();
    std::string text = report->json.dump(2) + "\n";
    TV_TRY(writeBytesAtomically(o->json, text.data(), text.size()));
    if (!o->csv.empty())
      TV_TRY(writeBytesAtomically(o->csv, report->sweepsCsv.data(), report->sweepsCsv.size()));
    if (!g.quiet) std::fprintf(stderr, "wrote %s\n", o->json.c_str());
    return 0;
  };
}

}  // namespace thinvol::app
