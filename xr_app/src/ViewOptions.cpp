#include "ViewOptions.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <tuple>

#include "scene/Curvature.hpp"
#include "scene/Flatten.hpp"
#include "scene/Shell.hpp"

namespace thinvol::app {

void addViewOptions(CLI::App& cmd, ViewOptions& o) {
  cmd.add_option("--mode", o.mode, "dvr, iso, iso-distance or mip (default: the demo's, else dvr)")
      ->check(CLI::IsMember({"dvr", "iso", "iso-distance", "mip"}))
      ->group("Rendering");
  cmd.add_option("--tf-min", o.tfMin, "Transfer-function window start (data units)")
      ->group("Rendering");
  cmd.add_option("--tf-max", o.tfMax, "Transfer-function window end (data units)")
      ->group("Rendering");
  cmd.add_option("--iso", o.iso, "Iso value for iso and iso-distance")->group("Rendering");
  cmd.add_option("--front", o.front, "Distance sampled before M_curv along the view ray, mm")
      ->check(CLI::NonNegativeNumber)
      ->group("Rendering");
  cmd.add_option("--back", o.back, "Distance sampled past M_curv along the view ray, mm")
      ->check(CLI::NonNegativeNumber)
      ->group("Rendering");
  cmd.add_option("--offset", o.offset,
                 "Signed slab offset along the view ray, mm (positive away from the viewer): "
                 "samples t in [offset - front, offset + back]")
      ->check(CLI::Range(-1e6, 1e6))
      ->group("Rendering");
  cmd.add_flag("--annotate", o.annotate,
               "Thin view: label the picture's edges with the directions (L/R, A/P, S/I) they "
               "run along on M_curv, and draw a scale bar in mm")
      ->group("Rendering");
  cmd.add_option("--step", o.step, "Marching step in voxels of the smallest spacing (default 0.5)")
      ->check(CLI::Range(1e-3, 64.0))
      ->group("Rendering");
  cmd.add_option("--tf-preset", o.tfPreset, "Transfer-function window from config/render.toml")
      ->group("Rendering");
  cmd.add_option("--config", o.configFile, "Settings file layered over config/render.toml")
      ->group("Rendering");
  cmd.add_flag("--context", o.context, "Classical view: the whole volume with M_curv inside")
      ->group("Rendering");
  cmd.add_option("--crop", o.crop, "Classical view crop box x0,y0,z0,x1,y1,z1 (mm)")
      ->delimiter(',')
      ->expected(6)
      ->group("Rendering");
  cmd.add_flag("--no-surface", o.noSurface, "Classical view: do not draw M_curv")
      ->group("Rendering");
  cmd.add_option("--camera", o.camera, "persp or ortho")
      ->check(CLI::IsMember({"persp", "ortho"}))
      ->capture_default_str()
      ->group("Camera");
  cmd.add_flag("--fit", o.fit, "Orthographic view along -z framed exactly on M_flat")
      ->group("Camera");
  cmd.add_option("--size", o.size, "Image size WxH (with --fit, W alone keeps the aspect)")
      ->group("Camera");
  cmd.add_option("--eye", o.eye, "Camera position x,y,z")
      ->delimiter(',')
      ->expected(3)
      ->group("Camera");
  cmd.add_option("--target", o.target, "Camera target x,y,z")
      ->delimiter(',')
      ->expected(3)
      ->group("Camera");
  cmd.add_option("--up", o.up,
                 "Camera up vector x,y,z (with --fit, the image's up in M_flat's xy-plane)")
      ->delimiter(',')
      ->expected(3)
      ->group("Camera");
  cmd.add_option("--fov", o.fov, "Vertical field of view in degrees (persp)")
      ->check(CLI::Range(1.0, 170.0))
      ->capture_default_str()
      ->group("Camera");
  cmd.add_option("--ortho-height", o.orthoHeight, "Height of the framed extent in mm (ortho)")
      ->check(CLI::PositiveNumber)
      ->group("Camera");
  cmd.add_flag("--backface", o.backface, "Thin view from -z: the inside of the sheet")
      ->group("Camera");
  cmd.add_option("--overlay", o.overlay,
                 "Thin view overlay: distortion (of M_flat) or crossing (rays past the focal "
                 "distance)")
      ->check(CLI::IsMember({"distortion", "crossing"}))
      ->group("Rendering");
  cmd.add_flag("--clamp-crossing", o.clampCrossing,
               "Limit front/back to 0.9 of the focal distance where transformed rays cross")
      ->group("Rendering");

  // Overlays of the classical view (views branch).
  cmd.add_flag("--wireframe", o.wireframe, "Classical view: draw M_curv's edges over its surface")
      ->group("Rendering");
  cmd.add_flag("--preintegrated", o.preintegrated,
               "dvr with a pre-integrated transfer function (slabs between samples)")
      ->group("Rendering");
  cmd.add_flag("--constant-thickness", o.constantThickness,
               "Thin view: scale front/back by 1/|cos| of the view angle (at most 4x)")
      ->group("Rendering");
  cmd.add_flag("--no-ess", o.noEss,
               "Turn empty-space skipping off (same image, for timing comparisons)")
      ->group("Rendering");
}

namespace {

bool parseSize(const std::string& s, int& w, int& h) {
  w = h = 0;
  auto x = s.find('x');
  try {
    std::size_t used = 0;
    if (x == std::string::npos) {
      w = std::stoi(s, &used);
      return used == s.size() && w > 0 && w <= 16384;
    }
    w = std::stoi(s.substr(0, x), &used);
    if (used != x) return false;
    h = std::stoi(s.substr(x + 1), &used);
    return used == s.size() - x - 1 && w > 0 && h > 0 && w <= 16384 && h <= 16384;
  } catch (...) {
    return false;
  }
}

glm::dvec3 vec3(const std::vector<double>& v) {
  return glm::dvec3(v[0], v[1], v[2]);
}

}  // namespace

namespace {

// A constant volume (or shell) has no window of its own: one unit above
// its value, so the defaults are always a valid window.
void widenEmpty(DataWindow& w) {
  if (!(w.tfMax > w.tfMin)) w.tfMax = w.tfMin + 1.0;
}

}  // namespace

DataWindow dataWindow(const LoadedScene& scene, double front, double back) {
  DataWindow w;
  const auto [vmin, vmax] = sceneValueRange(scene);
  w.tfMin = vmin + 0.25 * (vmax - vmin);
  w.tfMax = vmax;
  w.iso = 0.5 * (vmin + vmax);
  widenEmpty(w);
  const Volume* v = sampledVolume(scene);
  if (sceneType(scene) == VoxelType::U8 || !v) return w;
  w.stats = shellSampleStats(*v, scene.mesh.curved, scene.mesh.faces, front, back);
  if (w.stats.empty()) return w;
  std::tie(w.tfMin, w.tfMax) = percentileWindow(w.stats);
  w.iso = 0.5 * (w.tfMin + w.tfMax);
  widenEmpty(w);
  w.fromSamples = true;
  return w;
}

Result<ResolvedView> resolveView(const ViewOptions& o, const LoadedScene& scene) {
  auto config = loadRenderConfig(o.configFile);
  if (!config.ok()) return config.error();
  ResolvedView r;
  RenderParams& p = r.params;
  std::optional<TfPreset> preset;
  if (!o.tfPreset.empty()) {
    auto it = config->tfPresets.find(o.tfPreset);
    if (it == config->tfPresets.end()) {
      std::string known;
      for (const auto& [name, _] : config->tfPresets) known += (known.empty() ? "" : ", ") + name;
      return badInput("--tf-preset", "unknown preset '" + o.tfPreset + "'; known: " + known);
    }
    preset = it->second;
  }
  const PhantomMeta* meta = scene.meta ? &*scene.meta : nullptr;
  double minSpacing = scene.volume.minSpacing();
  r.front = o.front.value_or(meta ? meta->front : 2.0 * minSpacing);
  r.back = o.back.value_or(meta ? meta->back : 2.0 * minSpacing);
  p.mode = !o.mode.empty() ? *parseRenderMode(o.mode) : (meta ? meta->mode : RenderMode::Dvr);
  const bool derived = !meta && !(o.tfMin && o.tfMax && o.iso);
  const DataWindow data = derived ? dataWindow(scene, r.front, r.back) : DataWindow{};
  p.tfMin = o.tfMin.value_or(preset ? preset->tfMin : meta ? meta->tfMin : data.tfMin);
  p.tfMax = o.tfMax.value_or(preset ? preset->tfMax : meta ? meta->tfMax : data.tfMax);
  p.iso = o.iso.value_or(meta ? meta->iso : data.iso);
  if (!(p.tfMax > p.tfMin))
    return badInput("--tf-max", "must be greater than --tf-min (" + std::to_string(p.tfMin) + ")");
  p.stepVoxels = o.step.value_or(config->stepVoxels);
  p.earlyTerminationAlpha = config->earlyTerminationAlpha;
  p.isoRefinement = config->isoRefinement;
  p.opacityScale = config->opacityScale;
  p.drawSurface = !o.noSurface;
  p.preintegrated = o.preintegrated;
  p.constantThickness = o.constantThickness;
  p.emptySpaceSkipping = !o.noEss;
  if (o.preintegrated && p.mode != RenderMode::Dvr)
    return badInput("--preintegrated", "only applies to --mode dvr");
  if (o.constantThickness && o.context)
    return badInput("--constant-thickness", "only applies to the thin view; drop --context");
  r.offset = o.offset;
  r.annotate = o.annotate;
  if (o.annotate && o.context)
    return badInput("--annotate", "labels the thin view; drop --context");
  r.context = o.context;
  r.overlay = o.overlay;
  r.clampCrossing = o.clampCrossing;
  if (o.context && !o.overlay.empty())
    return badInput("--overlay", "colours the thin view; drop --context");
  if (o.wireframe && (!o.context || o.noSurface))
    return badInput("--wireframe",
                    "draws M_curv's edges in the classical view: needs --context "
                    "and the surface (no --no-surface)");
  p.wireframe = o.wireframe;
  if (!o.crop.empty()) {
    if (!o.context) return badInput("--crop", "only applies to the classical view (--context)");
    Box b{glm::min(vec3(o.crop), glm::dvec3(o.crop[3], o.crop[4], o.crop[5])),
          glm::max(vec3(o.crop), glm::dvec3(o.crop[3], o.crop[4], o.crop[5]))};
    p.crop = b;
  }
  applyMarchDefaults(*config, p, o.context);  // config/render.toml's, under the options

  glm::dvec3 lo, hi;
  boundingBox(scene.mesh.flat, lo, hi);
  int w = 0, h = 0;
  if (!o.size.empty() && !parseSize(o.size, w, h))
    return badInput("--size", "expected WxH or W (1..16384), got '" + o.size + "'");
  Camera& c = r.camera;
  if (o.fit) {
    if (o.context) return badInput("--fit", "frames M_flat and cannot be combined with --context");
    if (!o.eye.empty() || !o.target.empty())
      return badInput("--fit", "sets the camera itself; drop --eye/--target");
    if (w == 0) w = meta ? meta->fitWidth : 512;
    if (!o.up.empty() && !scene.mesh.flat.empty()) {
      // The view looks along -z at M_flat: its up must lie in the xy-plane.
      const glm::dvec3 u = vec3(o.up);
      if (!(glm::length(glm::dvec2(u)) > 1e-6 * glm::length(u)))
        return badInput("--up", "is along --fit's view direction (z); give a direction in "
                                "M_flat's plane, e.g. 1,0,0");
      c = Camera::fitUp(scene.mesh.flat, glm::dvec2(u), w, h);
    } else {
      if (h == 0) h = Camera::fitHeight(lo, hi, w);
      c = Camera::fit(lo, hi, w, h);
    }
    if (o.backface) {  // the same framing seen from -z (mirrored in x)
      c.eye.z = -c.eye.z;
    }
    return r;
  }
  if (w == 0) w = 640;
  if (h == 0) h = o.size.find('x') == std::string::npos ? (w * 3) / 4 : h;
  c.width = w;
  c.height = h;
  c.kind = o.camera == "ortho" ? Camera::Kind::Orthographic : Camera::Kind::Perspective;
  c.fovYDegrees = o.fov;
  double aspect = double(w) / double(h);
  double tanHalf = std::tan(0.5 * glm::radians(o.fov));
  if (!o.context) {
    // Thin view: M_flat seen from +z (or -z with --backface), framed.
    glm::dvec3 centre = 0.5 * (lo + hi);
    double extent = std::max((hi.x - lo.x) / aspect, hi.y - lo.y) * 1.1;
    double dist = 0.5 * extent / tanHalf;
    c.target = o.target.empty() ? centre : vec3(o.target);
    c.eye = o.eye.empty() ? centre + glm::dvec3(0, 0, o.backface ? -dist : dist) : vec3(o.eye);
    c.up = o.up.empty() ? glm::dvec3(0, 1, 0) : vec3(o.up);
    c.orthoHeight = o.orthoHeight.value_or(extent);
  } else {
    // Classical view: the volume box from an oblique direction, z up.
    glm::dvec3 a = scene.volume.indexToPhysical(glm::dvec3(0.0));
    glm::dvec3 b = scene.volume.indexToPhysical(glm::dvec3(sceneDims(scene) - glm::ivec3(1)));
    glm::dvec3 centre = 0.5 * (a + b);
    double radius = 0.5 * glm::length(b - a);
    double dist = radius / std::sin(0.5 * glm::radians(o.fov)) * 1.05;
    c.target = o.target.empty() ? centre : vec3(o.target);
    c.eye =
        o.eye.empty() ? centre + dist * glm::normalize(glm::dvec3(0.55, -1.0, 0.45)) : vec3(o.eye);
    c.up = o.up.empty() ? glm::dvec3(0, 0, 1) : vec3(o.up);
    c.orthoHeight = o.orthoHeight.value_or(2.2 * radius);
  }
  c.orthoWidth = c.orthoHeight * aspect;
  glm::dvec3 fwd = c.target - c.eye;
  if (!(glm::length(fwd) > 0.0)) return badInput("--eye", "must differ from --target");
  if (!(glm::length(glm::cross(fwd, c.up)) > 1e-9 * glm::length(fwd) * glm::length(c.up)))
    return badInput("--up", "must not be parallel to the view direction");
  return r;
}

void applyShellOptions(Shell& shell, const ResolvedView& view, bool quiet) {
  if (view.offset) shell.offset.assign(shell.vertexCount(), *view.offset);
  if (!view.clampCrossing && view.overlay.empty()) return;
  std::vector<PrincipalCurvature> curvature;
  if (view.clampCrossing || view.overlay == "crossing")
    curvature = principalCurvatures(shell.mesh.curved, shell.mesh.faces, shell.normals);
  if (view.clampCrossing) {
    std::size_t n = clampRayCrossing(shell, curvature);
    if (!quiet)
      std::fprintf(stderr, "clamp-crossing: front/back limited at %zu of %zu vertices\n", n,
                   shell.vertexCount());
  }
  if (view.overlay == "distortion") shell.overlay = distortionOverlay(shell.mesh);
  if (view.overlay == "crossing")
    shell.overlay = crossingOverlay(rayCrossingVertices(shell, curvature));
}

}  // namespace thinvol::app
