// thinvol flatten: M_flat from M_curv (LSCM or ARAP), with its distortion.
#include <chrono>
#include <cstdio>

#include "Commands.hpp"
#include "Progress.hpp"
#include "scene/Flatten.hpp"
#include "scene/Mesh.hpp"

namespace thinvol::app {

CommandRun addFlattenCommand(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::string curved, out, method = "arap";
    int iterations = 100;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("flatten", "Make M_flat from M_curv (ARAP or LSCM)");
  cmd->add_option("--curved", o->curved, "M_curv mesh (OBJ, PLY, OFF, STL), an open disc")
      ->required();
  cmd->add_option("-o,--out", o->out, "Output M_flat mesh; the format follows the extension")
      ->required();
  cmd->add_option("--method", o->method, "arap (Liu et al. 2008) or lscm (Levy et al. 2002)")
      ->check(CLI::IsMember({"arap", "lscm"}))
      ->capture_default_str();
  cmd->add_option("--iterations", o->iterations, "ARAP: at most this many local/global steps")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  return [o, &g]() -> Result<int> {
    auto raw = readMesh(o->curved);
    if (!raw.ok()) return raw.error();
    FlattenOptions fo;
    fo.method = o->method == "lscm" ? FlattenMethod::Lscm : FlattenMethod::Arap;
    fo.maxIterations = o->iterations;
    Progress progress("flatten", g.quiet);
    fo.progress = [&](double f) { progress.update(f); };
    auto t0 = std::chrono::steady_clock::now();
    auto flat = flattenMesh(raw->positions, raw->faces, fo, o->curved);
    if (!flat.ok()) return flat.error();
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.finish();
    TV_TRY(writeMesh(o->out, flat->flat, raw->faces));

    MeshPair pair{raw->positions, flat->flat, raw->faces};
    DistortionStats d = measureDistortion(pair);
    std::printf("flatten: %s, %zu vertices, %zu faces, %.2f s", o->method.c_str(),
                raw->positions.size(), raw->faces.size(), seconds);
    if (fo.method == FlattenMethod::Arap)
      std::printf(", %d iterations (%s)", flat->iterations,
                  flat->converged ? "converged" : "iteration cap reached");
    std::printf("\n");
    std::printf("  edge length RMS error  %.3g %%\n", 100.0 * d.edgeRmsRelative);
    std::printf("  area ratio             %.4f .. %.4f (flat / curved, per face)\n", d.areaRatioMin,
                d.areaRatioMax);
    std::printf("  angle distortion       mean %.3f deg, max %.3f deg\n", d.angleMeanDeg,
                d.angleMaxDeg);
    std::printf("  flipped faces          %zu\n", d.flippedFaces);
    if (!g.quiet) std::fprintf(stderr, "wrote %s\n", o->out.c_str());
    return 0;
  };
}

}  // namespace thinvol::app
