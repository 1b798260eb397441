// thinvol check: validates the inputs and prints a summary (spec §2).
#include <algorithm>
#include <cstdio>

#include "Commands.hpp"
#include "SceneInputs.hpp"
#include "scene/Curvature.hpp"
#include "scene/Shell.hpp"

namespace thinvol::app {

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
    auto scene = loadScene(o->inputs);
    if (!scene.ok()) return scene.error();
    for (const auto& w : scene->warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    const Volume& v = scene->volume;
    auto [vmin, vmax] = v.valueRange();
    glm::dvec3 s = v.spacing(), org = v.origin();
    std::printf("volume %s\n", scene->volumeName.c_str());
    std::printf("  dimensions   %d x %d x %d (%s)\n", v.dims().x, v.dims().y, v.dims().z,
                std::string(toString(v.type())).c_str());
    std::printf("  spacing      %g, %g, %g mm\n", s.x, s.y, s.z);
    std::printf("  origin       %g, %g, %g mm\n", org.x, org.y, org.z);
    std::printf("  value range  %g .. %g\n", vmin, vmax);
    MeshTopology topo = analyseTopology(scene->mesh.curved.size(), scene->mesh.faces);
    std::printf("meshes %s, %s\n", scene->curvedName.c_str(), scene->flatName.c_str());
    std::printf(
        "  vertices     %zu\n  faces        %zu\n  boundary loops %zu\n  euler char   %ld\n",
        topo.vertices, topo.faces, topo.boundaryLoops, topo.eulerCharacteristic);
    double front = o->front, back = o->back;
    if (scene->meta && cmd->count("--front") == 0) front = scene->meta->front;
    if (scene->meta && cmd->count("--back") == 0) back = scene->meta->back;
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
    // Overlap of M_curv's box with the volume's physical box.
    glm::dvec3 mlo, mhi;
    shell.curvedBounds(mlo, mhi);
    glm::dvec3 vlo(std::numeric_limits<double>::infinity()), vhi(-vlo);
    for (int c = 0; c < 8; ++c) {
      glm::dvec3 idx((c & 1) ? v.dims().x - 1 : 0, (c & 2) ? v.dims().y - 1 : 0,
                     (c & 4) ? v.dims().z - 1 : 0);
      glm::dvec3 p = v.indexToPhysical(idx);
      vlo = glm::min(vlo, p);
      vhi = glm::max(vhi, p);
    }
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
    if (frac <= 0.0)
      return badInput(scene->curvedName,
                      "M_curv lies entirely outside the volume (check --mesh-units)");
    if (frac < 0.999 && !g.quiet)
      std::fprintf(stderr, "warning: part of M_curv lies outside the volume\n");
    return 0;
  };
}

}  // namespace thinvol::app
