// Scaling (issue 6 item 4): thin-pass time against image size, volume size
// and mesh faces on the synthetic sheet scene, and the paper's Table 1
// configurations (volume dimensions, faces, samples per ray) as synthetic
// scenes, our time beside the paper's fps (GTX 1080).
#include <cmath>
#include <cstdio>

#include "BenchContext.hpp"
#include "scene/Shell.hpp"

namespace thinvol::bench {

namespace {

struct SheetScene {
  Volume volume;
  Shell shell;
};

// The synthetic sheet volume with a mesh of about `faces` faces following its
// sheet, front = back = `half` mm.
SheetScene sheetScene(glm::ivec3 dims, int faces, double half) {
  SheetScene s{syntheticSheetVolume(dims), {}};
  const double w = dims.x - 3.0, h = dims.y - 3.0;
  int nx = 1, ny = 1;
  gridForFaces(faces, w, h, nx, ny);
  MeshPair mesh = gridSheet(nx, ny, w, h, [&](double u, double v) {
    return glm::dvec3(1.0 + u, 1.0 + v, sheetHeight(dims, 1.0 + u));
  });
  s.shell = Shell::build(std::move(mesh), half, half);
  return s;
}

struct Point {
  double gpuMs = -1.0, frameMs = -1.0;
  int width = 0, height = 0;
};

Result<Point> timeThin(BenchContext& ctx, const Shell& shell, int side, const RenderParams& p) {
  Camera cam = fitCameraForPixels(shell.mesh, side * side);
  auto t = timeRender(
      *ctx.gpu, [&](gpu::GpuRenderStats* s) { return ctx.gpu->renderThin(cam, p, s); },
      ctx.sizes.warmup, ctx.sizes.scalingRepeats);
  if (!t) return t.error();
  return Point{t->gpuMs, t->frameMs, cam.width, cam.height};
}

RenderParams sheetParams(RenderMode mode, double stepVoxels) {
  RenderParams p;
  p.mode = mode;
  p.tfMin = 40.0;
  p.tfMax = 300.0;
  p.iso = 128.0;
  p.stepVoxels = stepVoxels;
  return p;
}

nlohmann::json row(const char* axis, double value, const Point& pt, glm::ivec3 dims,
                   std::size_t faces, double samples) {
  return {{"axis", axis},
          {"value", value},
          {"width", pt.width},
          {"height", pt.height},
          {"volume", {dims.x, dims.y, dims.z}},
          {"faces", faces},
          {"samples_per_ray", samples},
          {"gpu_ms", pt.gpuMs},
          {"frame_ms", pt.frameMs}};
}

struct Table1Row {
  const char* dataset;
  RenderMode mode;
  glm::ivec3 dims;
  int faces;
  int samples;
  double fps;
  double half;  // front = back (mm = voxels): the Armadillo's rays are much longer
};

// Table 1 of the paper (volume dim., #faces, #samples, fps).
const Table1Row kTable1[] = {
    {"battery", RenderMode::Dvr, {704, 664, 1024}, 2540, 30, 65, 4.0},
    {"silver_scroll", RenderMode::Iso, {400, 408, 1834}, 884352, 80, 66, 4.0},
    {"papyrus", RenderMode::Dvr, {1812, 424, 1492}, 210000, 50, 42, 4.0},
    {"armadillo", RenderMode::Iso, {624, 830, 997}, 780, 1400, 66, 100.0},
    {"ribcage", RenderMode::Dvr, {512, 512, 264}, 990, 60, 64, 4.0},
    {"knee", RenderMode::Dvr, {160, 384, 384}, 6752, 80, 65, 4.0},
};

}  // namespace

Result<void> runScaling(BenchContext& ctx, nlohmann::json& out) {
  out["scaling"] = nlohmann::json::array();
  out["table1"] = nlohmann::json::array();
  if (!ctx.gpu) return {};
  const double half = 4.0, step = 0.5;  // 16 samples per ray
  const double samples = 2.0 * half / step;
  const RenderParams p = sheetParams(RenderMode::Dvr, step);
  const int baseSide = ctx.sizes.imageSides.front();
  char line[200];
  {
    const glm::ivec3 dims(128, 128, 64);
    SheetScene s = sheetScene(dims, 20'000, half);
    TV_TRY(ctx.gpu->setVolume(s.volume));
    TV_TRY(ctx.gpu->setShell(s.shell));
    for (int side : ctx.sizes.imageSides) {
      auto pt = timeThin(ctx, s.shell, side, p);
      if (!pt) return pt.error();
      out["scaling"].push_back(row("image", side, *pt, dims, s.shell.mesh.faces.size(), samples));
      std::snprintf(line, sizeof line, "scaling image %d^2: %.2f ms GPU", side, pt->gpuMs);
      ctx.log(line);
    }
    for (int faces : ctx.sizes.meshFaces) {
      SheetScene m = sheetScene(dims, faces, half);
      TV_TRY(ctx.gpu->setShell(m.shell));
      auto pt = timeThin(ctx, m.shell, baseSide, p);
      if (!pt) return pt.error();
      out["scaling"].push_back(row("faces", double(m.shell.mesh.faces.size()), *pt, dims,
                                   m.shell.mesh.faces.size(), samples));
      std::snprintf(line, sizeof line, "scaling faces %zu: %.2f ms GPU", m.shell.mesh.faces.size(),
                    pt->gpuMs);
      ctx.log(line);
    }
  }
  for (int side : ctx.sizes.volumeSides) {
    const glm::ivec3 dims(side);
    SheetScene s = sheetScene(dims, 20'000, half);
    TV_TRY(ctx.gpu->setVolume(s.volume));
    TV_TRY(ctx.gpu->setShell(s.shell));
    auto pt = timeThin(ctx, s.shell, baseSide, p);
    if (!pt) return pt.error();
    out["scaling"].push_back(row("volume", side, *pt, dims, s.shell.mesh.faces.size(), samples));
    std::snprintf(line, sizeof line, "scaling volume %d^3: %.2f ms GPU", side, pt->gpuMs);
    ctx.log(line);
  }

  for (const Table1Row& t : kTable1) {
    double bytes = double(t.dims.x) * t.dims.y * t.dims.z;
    nlohmann::json r = {{"dataset", t.dataset},
                        {"mode", std::string(toString(t.mode))},
                        {"volume", {t.dims.x, t.dims.y, t.dims.z}},
                        {"faces", t.faces},
                        {"samples_per_ray", t.samples},
                        {"paper_fps", t.fps},
                        {"paper_ms", 1000.0 / t.fps}};
    if (bytes > ctx.sizes.table1MaxBytes) {
      r["skipped"] = "volume of " + std::to_string(std::llround(bytes / 1e6)) +
                     " MB over this run's limit of " +
                     std::to_string(std::llround(ctx.sizes.table1MaxBytes / 1e6)) + " MB";
      out["table1"].push_back(r);
      continue;
    }
    SheetScene s = sheetScene(t.dims, t.faces, t.half);
    auto setV = ctx.gpu->setVolume(s.volume);
    if (!setV) {
      r["skipped"] = setV.error().message();
      out["table1"].push_back(r);
      continue;
    }
    TV_TRY(ctx.gpu->setShell(s.shell));
    RenderParams tp = sheetParams(t.mode, 2.0 * t.half / t.samples);
    auto pt = timeThin(ctx, s.shell, ctx.sizes.table1Side, tp);
    if (!pt) return pt.error();
    r["faces_built"] = s.shell.mesh.faces.size();
    r["width"] = pt->width;
    r["height"] = pt->height;
    r["step_voxels"] = tp.stepVoxels;
    r["gpu_ms"] = pt->gpuMs;
    r["frame_ms"] = pt->frameMs;
    out["table1"].push_back(r);
    std::snprintf(line, sizeof line, "table1 %s: %.2f ms GPU (paper: %.0f fps = %.1f ms)",
                  t.dataset, pt->gpuMs, t.fps, 1000.0 / t.fps);
    ctx.log(line);
  }
  return {};
}

}  // namespace thinvol::bench
