// thinvol bench: benchmarks, measured side by side in one run. So far the
// brush evaluation (issue 4: one evaluation over 1 M vertices < 2 ms on one
// core); the run-time-against-error sweeps and the GPU ratios of the bench
// issue come with the rest of the Vulkan renderer.
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "Commands.hpp"
#include "interaction/Brush.hpp"
#include "scene/AtomicFile.hpp"

namespace thinvol::app {

CommandRun addBenchCommand(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    bool quick = false;
    std::string json, csv;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("bench", "Benchmarks (so far: brush evaluation time)");
  cmd->add_flag("--quick", o->quick, "Fewer repetitions");
  cmd->add_option("--json", o->json, "Write the results as JSON")->required();
  cmd->add_option("--csv", o->csv, "Also write the brush timings as CSV");
  return [o, &g]() -> Result<int> {
    const int repeats = o->quick ? 50 : 200;
    nlohmann::json out;
    out["device"] = "cpu (one core)";
    out["brush"] = nlohmann::json::array();
    std::string csv = "vertices,ms\n";
    double ms1M = 0.0;
    for (std::size_t n : {std::size_t(10'000), std::size_t(100'000), std::size_t(1'000'000)}) {
      double ms = interaction::measureBrushMilliseconds(n, repeats);
      out["brush"].push_back({{"vertices", n}, {"ms", ms}});
      csv += std::to_string(n) + "," + std::to_string(ms) + "\n";
      if (n == 1'000'000) ms1M = ms;
      if (!g.quiet)
        std::fprintf(stderr, "brush: %zu vertices: %.4f ms (median of %d)\n", n, ms, repeats);
    }
    out["ratios"] = {{"brush_ms_1M", ms1M}};
    std::string text = out.dump(2) + "\n";
    TV_TRY(writeBytesAtomically(o->json, text.data(), text.size()));
    if (!o->csv.empty()) TV_TRY(writeBytesAtomically(o->csv, csv.data(), csv.size()));
    return 0;
  };
}

}  // namespace thinvol::app
