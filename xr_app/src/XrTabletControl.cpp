#include "XrTabletControl.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>

namespace thinvol::app {

namespace {

std::string toolName(const interaction::ToolSettings& t) {
  return std::string(interaction::toString(t.tool)) + (t.sign > 0 ? " +" : " -");
}

}  // namespace

Camera panelLabelCamera(const glm::dvec3& flatLo, const glm::dvec3& flatHi) {
  const double w = std::max(flatHi.x - flatLo.x, 1e-9), h = std::max(flatHi.y - flatLo.y, 1e-9);
  const int n = kPanelLabelPixels;
  const int W = w >= h ? n : std::max(64, int(std::lround(n * w / h)));
  const int H = w >= h ? std::max(64, int(std::lround(n * h / w))) : n;
  return Camera::fit(flatLo, flatHi, W, H);
}

XrTabletControl::XrTabletControl(XrTabletTargets targets, std::pair<double, double> valueRange,
                                 double minSpacing)
    : t_(std::move(targets)) {
  const RenderParams& p = t_.loop.params();
  const auto [vmin, vmax] = valueRange;
  PanelState& s = state_;
  s.mode = int(p.mode);
  s.tfMin = float(p.tfMin);
  s.tfMax = float(p.tfMax);
  s.iso = float(p.iso);
  s.valueMin = float(std::min(vmin, p.tfMin));
  s.valueMax = float(std::max(vmax, p.tfMax));
  s.step = float(p.stepVoxels);
  s.front = float(t_.settings.front);
  s.back = float(t_.settings.back);
  s.offset = t_.shell.offset.empty() ? 0.0f : float(t_.shell.offset[0]);
  s.offsetStep = float(minSpacing);
  s.lengthMax = float(
      std::max({10.0 * minSpacing, 2.0 * t_.settings.front, 2.0 * t_.settings.back}));
  s.context = t_.loop.miniatureVisible();  // the miniature is shown (--no-miniature: hidden)
  s.brushSizeUnit = "deg";
  s.brushSizeMin = 0.5f;
  s.brushSizeMax = 45.0f;
  s.showPanelWidth = true;
  s.panelWidth = float(glm::length(glm::dvec3(t_.interaction.T_local_flat()[0])) *
                       (t_.flatHi.x - t_.flatLo.x));
  s.vertexCount = t_.shell.mesh.flat.size();
  s.hasSession = bool(t_.save);
  s.showSelectMode = true;
}

Result<void> XrTabletControl::frame(XrTablet& tablet, double frameMs, double dt) {
  PanelState& s = state_;
  const interaction::ToolSettings before = t_.interaction.tool();
  s.tool = int(before.tool);
  s.sign = before.sign;
  s.strength = float(before.strength);
  s.brushSize = float(before.shape.angleDegrees);
  s.frameMs = frameMs;
  s.gpuMs = t_.loop.lastGpuMs();
  s.renders = t_.renderer.rendersIssued();
  s.selectMode = t_.interaction.selectMode();
  s.selected = t_.interaction.selection().count();
  const bool selectModeBefore = s.selectMode;
  const float widthBefore = s.panelWidth;
  const bool contextBefore = s.context;

  updateLabels();
  const PanelActions a = tablet.draw(s, dt);

  interaction::ToolSettings tool = before;
  tool.tool = interaction::Tool(std::clamp(s.tool, 0, 4));
  tool.sign = s.sign >= 0 ? +1 : -1;
  tool.strength = std::max(0.0, double(s.strength));
  tool.shape.angleDegrees = std::clamp(double(s.brushSize), 0.5, 45.0);
  if (tool.tool != before.tool || tool.sign != before.sign || tool.strength != before.strength ||
      tool.shape.angleDegrees != before.shape.angleDegrees) {
    {
      std::lock_guard<std::mutex> lock(t_.shellMutex);
      t_.interaction.setTool(tool);
    }
    if (t_.verbose) std::fprintf(stderr, "xr: tablet tool %s\n", toolName(tool).c_str());
    if (t_.markDirty) t_.markDirty();
  }
  if (a.viewChanged) {
    RenderParams p = t_.loop.params();
    p.mode = RenderMode(std::clamp(s.mode, 0, 3));
    p.tfMin = s.tfMin;
    p.tfMax = s.tfMax;
    p.iso = s.iso;
    p.stepVoxels = std::max(0.05, double(s.step));
    if (!(p == t_.loop.params())) {
      t_.loop.setParams(p);
      {
        std::lock_guard<std::mutex> lock(t_.shellMutex);
        t_.settings.render = p;
      }
      if (t_.verbose)
        std::fprintf(stderr, "xr: tablet view %s\n", std::string(toString(p.mode)).c_str());
      if (t_.markDirty) t_.markDirty();
    }
  }
  if (s.context != contextBefore) {
    t_.loop.setMiniatureVisible(s.context);
    if (t_.verbose) std::fprintf(stderr, "xr: tablet miniature %s\n", s.context ? "on" : "off");
  }
  applySelection(a, selectModeBefore);
  if (a.lengthsChanged) TV_TRY(applyLengths());
  if (a.offsetChanged) TV_TRY(applyOffsets([o = double(s.offset)](double) { return o; }));
  if (a.layerStep != 0) TV_TRY(stepLayer(a.layerStep));
  if (a.undo || a.redo) TV_TRY(undo(a.redo));
  if (s.panelWidth != widthBefore) applyPanelWidth();
  if (a.save && t_.save) {
    auto r = t_.save();
    s.status = r.ok() ? "saved" : "save failed: " + r.error().message();
    if (t_.verbose) std::fprintf(stderr, "xr: tablet %s\n", s.status.c_str());
  }
  return {};
}

Result<void> XrTabletControl::applyLengths() {
  std::lock_guard<std::mutex> lock(t_.shellMutex);
  Shell& sh = t_.shell;
  interaction::ChangeSet cs;
  for (std::uint32_t v = 0; v < sh.front.size(); ++v) {
    if (sh.front[v] == state_.front && sh.back[v] == state_.back) continue;
    const double o = sh.offset.empty() ? 0.0 : sh.offset[v];
    cs.changes.push_back({v, sh.front[v], state_.front, sh.back[v], state_.back, sh.mesh.curved[v],
                          sh.mesh.curved[v], o, o});
    sh.front[v] = state_.front;
    sh.back[v] = state_.back;
  }
  t_.settings.front = state_.front;
  t_.settings.back = state_.back;
  if (cs.empty()) return {};
  t_.interaction.undo().push(std::move(cs));
  if (t_.markDirty) t_.markDirty();
  return t_.renderer.updateShellVertices(sh, 0, std::uint32_t(sh.front.size()));
}

Result<void> XrTabletControl::applyOffsets(const std::function<double(double)>& f) {
  std::lock_guard<std::mutex> lock(t_.shellMutex);
  Shell& sh = t_.shell;
  interaction::ChangeSet cs = interaction::mapOffsets(sh, f);
  if (cs.empty()) return {};
  t_.interaction.undo().push(std::move(cs));
  if (t_.markDirty) t_.markDirty();
  return t_.renderer.updateShellVertices(sh, 0, std::uint32_t(sh.front.size()));
}

Result<void> XrTabletControl::stepLayer(int steps) {
  if (steps == 0) return {};
  PanelState& s = state_;
  const double d = steps * double(s.offsetStep);
  s.offset += float(d);
  TV_TRY(applyOffsets([d](double o) { return o + d; }));
  if (t_.verbose)
    std::fprintf(stderr, "xr: layer %+d voxel%s: offset %.4g mm\n", steps,
                 std::abs(steps) == 1 ? "" : "s", s.offset);
  return {};
}

void XrTabletControl::updateLabels() {
  PanelState& s = state_;
  s.canUndo = t_.interaction.undo().canUndo();
  s.canRedo = t_.interaction.undo().canRedo();
  s.undoCount = t_.interaction.undo().undoCount();
  updateOrientation();
}

void XrTabletControl::updateOrientation() {
  PanelState& s = state_;
  if (!s.annotate) {
    if (labels_.valid || orientedAt_) {
      labels_ = {};
      pendingLabels_ = ImageRGBA{};
      orientedAt_.reset();
      if (t_.verbose) std::fprintf(stderr, "xr: panel labels off\n");
    }
    return;
  }
  const std::pair<std::size_t, float> key{s.undoCount + (s.canRedo ? 1u << 30 : 0u), s.panelWidth};
  if (orientedAt_ && *orientedAt_ == key) return;
  orientedAt_ = key;
  std::lock_guard<std::mutex> lock(t_.shellMutex);
  if (!annotator_) annotator_ = std::make_unique<ThinViewAnnotator>(t_.shell);
  // The panel shows M_flat with its x to the right and y up, life-size
  // times the panel's width over M_flat's; the labels' image covers
  // M_flat's box and does not depend on the width.
  const Camera cam = panelLabelCamera(t_.flatLo, t_.flatHi);
  const ViewAnnotation a = annotator_->at(cam);
  const bool same = a.valid == labels_.valid && a.right == labels_.right &&
                    a.left == labels_.left && a.up == labels_.up && a.down == labels_.down &&
                    a.barMm == labels_.barMm && a.barPixels == labels_.barPixels;
  if (!same) {
    labels_ = a;
    ImageRGBA image;
    if (a.valid) {
      image = ImageRGBA(cam.width, cam.height);
      drawAnnotation(image, a);
    }
    pendingLabels_ = std::move(image);
    if (t_.verbose && a.valid)
      std::fprintf(stderr, "xr: panel labels right %s, left %s, up %s, down %s, bar %g mm\n",
                   a.right.c_str(), a.left.c_str(), a.up.c_str(), a.down.c_str(), a.barMm);
  }
  if (!a.valid) {
    s.orientation.clear();
    return;
  }
  const double flatMm = t_.flatHi.x - t_.flatLo.x;
  const double scale = flatMm > 0.0 ? 1000.0 * double(s.panelWidth) / flatMm : 0.0;
  char line[160];
  std::snprintf(line, sizeof line,
                "panel centre: right %s, left %s, up %s, down %s; 1 mm of M_flat is %.3g mm on "
                "the panel",
                a.right.c_str(), a.left.c_str(), a.up.c_str(), a.down.c_str(), scale);
  s.orientation = line;
  if (t_.verbose) std::fprintf(stderr, "xr: tablet orientation %s\n", line);
}

Result<void> XrTabletControl::undo(bool redo) {
  std::lock_guard<std::mutex> lock(t_.shellMutex);
  Shell& sh = t_.shell;
  const bool done = redo ? t_.interaction.undo().redo(sh) : t_.interaction.undo().undo(sh);
  if (!done) return {};
  if (t_.verbose) std::fprintf(stderr, "xr: tablet %s\n", redo ? "redo" : "undo");
  if (t_.markDirty) t_.markDirty();
  TV_TRY(t_.renderer.updateShellVertices(sh, 0, std::uint32_t(sh.front.size())));
  return t_.renderer.updateShellFaces(sh, 0, std::uint32_t(sh.mesh.faces.size()));
}

void XrTabletControl::applySelection(const PanelActions& a, bool selectModeBefore) {
  PanelState& s = state_;
  XrSelection& sel = t_.interaction.selection();
  {
    // The overlay the selection rewrites reaches the GPU in the frame
    // loop's next upload (XrSelection::takeChanged).
    std::lock_guard<std::mutex> lock(t_.shellMutex);
    if (s.selectMode != selectModeBefore) {
      t_.interaction.setSelectMode(s.selectMode);
      if (t_.verbose)
        std::fprintf(stderr, "xr: tablet select mode %s\n", s.selectMode ? "on" : "off");
    }
    if (a.expandSelection) {
      sel.expand(s.expandMin, s.expandMax);
      if (t_.verbose)
        std::fprintf(stderr, "xr: tablet expand [%.2f, %.2f] mm: %zu vertices\n", s.expandMin,
                     s.expandMax, sel.count());
    }
    if (a.clearSelection) {
      sel.clear();
      if (t_.verbose) std::fprintf(stderr, "xr: tablet selection cleared\n");
    }
  }
  s.selected = sel.count();
  // The crop changes once the rectangle is let go, not on every frame of a
  // drag.
  if (sel.dragging()) return;
  // selectionBox is a pass over every vertex: only when the mask, the
  // toggle or M_curv (a finished stroke, an undo or redo: the vertex tool
  // moves it) changed since the last time.
  const CropKey key{sel.generation(), s.cropBox, t_.interaction.strokes(),
                    t_.interaction.undo().undoCount()};
  if (cropKey_ && *cropKey_ == key) return;
  cropKey_ = key;
  std::optional<Box> crop;
  if (s.cropBox && sel.count() > 0) crop = sel.box();
  if (crop != crop_) {
    crop_ = crop;
    if (t_.setCrop) t_.setCrop(crop);
    if (t_.verbose) {
      if (crop)
        std::fprintf(stderr, "xr: tablet crop box (%.2f, %.2f, %.2f) - (%.2f, %.2f, %.2f) mm\n",
                     crop->lo.x, crop->lo.y, crop->lo.z, crop->hi.x, crop->hi.y, crop->hi.z);
      else
        std::fprintf(stderr, "xr: tablet crop box off\n");
    }
  }
}

void XrTabletControl::applyPanelWidth() {
  // Rescale about the panel's centre, which stays where it is.
  const double widthMm = std::max(t_.flatHi.x - t_.flatLo.x, 1e-9);
  const glm::dmat4& T = t_.interaction.T_local_flat();
  const double scale = glm::length(glm::dvec3(T[0]));
  const double want = std::max(0.01, double(state_.panelWidth)) / widthMm;
  const glm::dvec3 c = 0.5 * (t_.flatLo + t_.flatHi);
  glm::dmat4 S = glm::translate(glm::dmat4(1.0), c);
  S = glm::scale(S, glm::dvec3(want / scale));
  S = glm::translate(S, -c);
  {
    std::lock_guard<std::mutex> lock(t_.shellMutex);
    t_.interaction.setT_local_flat(T * S);
  }
  if (t_.verbose) std::fprintf(stderr, "xr: tablet panel width %.2f m\n", state_.panelWidth);
}

}  // namespace thinvol::app
