// thinvol check: validates the inputs and prints a summary (spec §2).
#include <algorithm>
#include <cstdio>
#include <string>

#include "Commands.hpp"
#include "SceneInputs.hpp"
#include "Streaming.hpp"
#include "ViewOptions.hpp"
#include "scene/Curvature.hpp"
#include "scene/Residency.hpp"
#include "scene/Shell.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol::app {
namespace {

// The GPU brick size the streaming renderer uploads.
const int kStreamBrick = gpu::StreamerOptions().brickSize;

// A chunked source, described from its metadata alone (nothing read).
void printSource(const VolumeSource& src) {
  const SourceLevel& l0 = src.level(0);
  std::printf("volume %s\n", src.name().c_str());
  std::printf("  format       %s (read lazily)\n", src.format().c_str());
  std::printf("  dimensions   %d x %d x %d (%s), %s\n", l0.dims.x, l0.dims.y, l0.dims.z,
              std::string(toString(src.type())).c_str(),
              byteText(l0.voxelCount() * bytesPerVoxel(src.type())).c_str());
  std::printf("  spacing      %g, %g, %g mm\n", l0.spacing.x, l0.spacing.y, l0.spacing.z);
  std::printf("  origin       %g, %g, %g mm\n", l0.origin.x, l0.origin.y, l0.origin.z);
  std::printf("  fill value   %g\n", src.fillValue());
  std::printf("  render       %s\n",
              shouldStream(src, "auto", defaultMemoryBudget())
                  ? "streamed: only the view's bricks, through the GPU brick pool"
                  : "read whole (--streaming on streams it)");
  for (int l = 0; l < src.levelCount(); ++l) {
    const SourceLevel& s = src.level(l);
    std::printf("  level %-6d %d x %d x %d, chunks %d x %d x %d, spacing %g mm\n", l, s.dims.x,
                s.dims.y, s.dims.z, s.chunk.x, s.chunk.y, s.chunk.z, s.spacing.x);
  }
}

// What the thin view needs of each level: the shell's exact brick set (any
// camera, any mode: gradients included), before anything is read.
void printShellBricks(const VolumeSource& src, const Shell& shell) {
  ResidencyParams rp;
  rp.gradients = true;
  std::printf("shell bricks (%d^3, any camera and mode; read only these)\n", kStreamBrick);
  for (int l = 0; l < src.levelCount(); ++l) {
    const ResidencyStats st =
        shellBricks(shell, rp, src.level(l), kStreamBrick).stats(bytesPerVoxel(src.type()));
    std::printf("  level %-6d %llu of %llu bricks (%.3f%%), %s\n", l,
                static_cast<unsigned long long>(st.bricks),
                static_cast<unsigned long long>(st.totalBricks), 100.0 * st.fraction,
                byteText(st.bytes).c_str());
  }
}

// The values the thin view samples around M_curv and the transfer-function
// defaults render/desktop/xr derive from them (ViewOptions' dataWindow).
void printSamples(const LoadedScene& scene, double front, double back) {
  if (scene.meta) return;  // the demos bring their own settings
  const DataWindow w = dataWindow(scene, front, back);
  std::printf("shell samples (M_curv -%g .. +%g mm along the face normals)\n", front, back);
  if (!w.stats.empty() || w.stats.nonFinite > 0) {
    const SampleStats& s = w.stats;
    std::printf("  samples      %llu finite, %llu non-finite\n",
                static_cast<unsigned long long>(s.samples),
                static_cast<unsigned long long>(s.nonFinite));
    if (!s.empty())
      std::printf("  percentiles  1%%: %g  50%%: %g  99.5%%: %g  (min %g, max %g)\n", s.p01, s.p50,
                  s.p995, s.min, s.max);
  } else if (scene.source) {
    std::printf("  not sampled  (read lazily: nothing is read by check)\n");
    std::printf("  default TF   from the coarsest level's samples when render, desktop or xr "
                "open it\n");
    return;
  } else if (sceneType(scene) == VoxelType::U8) {
    std::printf("  not sampled  (uint8: the value range rule)\n");
  } else {
    std::printf("  none         (no face of M_curv meets the volume)\n");
  }
  std::printf("  default TF   %g .. %g, iso %g (%s)\n", w.tfMin, w.tfMax, w.iso,
              w.fromSamples ? "1st to 99.5th percentile of the samples"
                            : "a quarter into the value range .. its maximum");
}

}  // namespace

CommandRun addCheckCommand(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    SceneInputOptions inputs;
    double front = 1.0, back = 1.0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("check", "Validate a volume and mesh pair and print a summary");
  addSceneInputOptions(*cmd, o->inputs);
  cmd->add_option("--front", o->front,
                  "Front length for the ray-crossing count, mm (default: the demo's, else 1)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--back", o->back,
                  "Back length for the ray-crossing count, mm (default: the demo's, else 1)")
      ->check(CLI::NonNegativeNumber);
  return [o, &g, cmd]() -> Result<int> {
    o->inputs.quiet = g.quiet;
    o->inputs.lazyVolume = true;
    o->inputs.checkPlacement = false;  // reported below, with the overlap
    auto scene = loadScene(o->inputs);
    if (!scene.ok()) return scene.error();
    for (const auto& w : scene->warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    const Volume& v = scene->volume;
    const glm::ivec3 dims = sceneDims(*scene);
    if (scene->source) {
      printSource(*scene->source);
    } else {
      auto [vmin, vmax] = v.valueRange();
      glm::dvec3 s = v.spacing(), org = v.origin();
      std::printf("volume %s\n", scene->volumeName.c_str());
      std::printf("  dimensions   %d x %d x %d (%s)\n", dims.x, dims.y, dims.z,
                  std::string(toString(v.type())).c_str());
      std::printf("  spacing      %g, %g, %g mm\n", s.x, s.y, s.z);
      std::printf("  origin       %g, %g, %g mm\n", org.x, org.y, org.z);
      std::printf("  value range  %g .. %g\n", vmin, vmax);
      if (v.type() == VoxelType::F32)
        std::printf("  non-finite   %zu voxels (NaN/Inf: missing data, transparent)\n",
                    v.nonFiniteCount());
    }
    MeshTopology topo = analyseTopology(scene->mesh.curved.size(), scene->mesh.faces);
    std::printf("meshes %s, %s\n", scene->curvedName.c_str(), scene->flatName.c_str());
    std::printf(
        "  vertices     %zu\n  faces        %zu\n  boundary loops %zu\n  euler char   %ld\n",
        topo.vertices, topo.faces, topo.boundaryLoops, topo.eulerCharacteristic);
    const FlatOverlap overlap = flatOverlaps(scene->mesh);
    std::printf("  flat overlaps %llu face pairs (%llu faces)%s\n",
                static_cast<unsigned long long>(overlap.pairs),
                static_cast<unsigned long long>(overlap.faces), overlap.capped ? ", or more" : "");
    if (overlap.pairs > 0 && !g.quiet)
      std::fprintf(stderr,
                   "warning: M_flat overlaps itself at %llu faces: the thin view shows the "
                   "higher-numbered face there (flatten M_curv again: thinvol flatten)\n",
                   static_cast<unsigned long long>(overlap.faces));
    double front = o->front, back = o->back;
    if (scene->meta && cmd->count("--front") == 0) front = scene->meta->front;
    if (scene->meta && cmd->count("--back") == 0) back = scene->meta->back;
    printSamples(*scene, front, back);
    const Placement pl = meshPlacement(o->inputs, *scene);  // before the mesh moves
    Shell shell = Shell::build(std::move(scene->mesh), front, back);
    std::printf("frame fallbacks (%llu in all)\n",
                static_cast<unsigned long long>(shell.fallbacks.total()));
    for (int i = 0; i < kFallbackCount; ++i)
      std::printf("  %-22s %llu\n", std::string(toString(Fallback(i))).c_str(),
                  static_cast<unsigned long long>(shell.fallbacks.n[i]));
    // Paper Sect. 7: where front/back pass the focal distance, rays cross.
    auto curvature = principalCurvatures(shell.mesh.curved, shell.mesh.faces, shell.normals);
    auto crossing = rayCrossingVertices(shell, curvature);
    std::size_t crossed = std::count(crossing.begin(), crossing.end(), std::uint8_t(1));
    std::printf(
        "ray crossing: %zu vertices (front %g mm, back %g mm; --clamp-crossing limits them)\n",
        crossed, front, back);
    if (scene->source) printShellBricks(*scene->source, shell);
    // Overlap of M_curv's box with the volume's physical box.
    glm::dvec3 mlo, mhi;
    shell.curvedBounds(mlo, mhi);
    glm::dvec3 vlo, vhi;
    sceneVoxelBox(*scene, vlo, vhi);
    glm::dvec3 ilo = glm::max(mlo, vlo), ihi = glm::min(mhi, vhi);
    glm::dvec3 ext = glm::max(ihi - ilo, glm::dvec3(0.0)),
               mext = glm::max(mhi - mlo, glm::dvec3(1e-30));
    // Fraction of the mesh box inside the volume box, per axis product (flat axes count as 1).
    double frac = 1.0;
    for (int a = 0; a < 3; ++a)
      frac *= (mhi[a] - mlo[a]) > 1e-12 ? ext[a] / mext[a]
                                        : ((mlo[a] >= vlo[a] && mlo[a] <= vhi[a]) ? 1.0 : 0.0);
    std::printf("overlap\n  M_curv box   [%g, %g, %g] .. [%g, %g, %g] mm\n", mlo.x, mlo.y, mlo.z,
                mhi.x, mhi.y, mhi.z);
    std::printf("  volume box   [%g, %g, %g] .. [%g, %g, %g] mm\n", vlo.x, vlo.y, vlo.z, vhi.x,
                vhi.y, vhi.z);
    std::printf("  inside       %.1f%% of the M_curv box\n", 100.0 * frac);
    std::printf("  vertices     %.1f%% inside the voxel box\n", 100.0 * pl.inside);
    std::string hint = " (check --mesh-units and --mesh-space)";
    if (!pl.flag.empty()) {
      std::printf("  placement    with %s %.1f%% of the vertices would be inside\n",
                  pl.flag.c_str(), 100.0 * pl.insideWithFlag);
      hint = "; with " + pl.flag + " " + std::to_string(int(std::lround(100.0 * pl.insideWithFlag))) +
             "% would be";
    }
    if (frac <= 0.0 || pl.inside <= 0.0)
      return badInput(scene->curvedName, "M_curv lies entirely outside the volume" + hint);
    if (pl.inside < 0.5 && !g.quiet)
      std::fprintf(stderr, "warning: only %.1f%% of M_curv's vertices lie inside the volume%s\n",
                   100.0 * pl.inside,
                   pl.flag.empty() ? "" : (" (try " + pl.flag + ")").c_str());
    if (frac < 0.999 && !g.quiet)
      std::fprintf(stderr, "warning: part of M_curv lies outside the volume\n");
    return 0;
  };
}

}  // namespace thinvol::app
