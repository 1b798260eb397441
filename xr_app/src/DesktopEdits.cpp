// What the mouse, the keys and the panel do in `thinvol desktop` (the paper's
// mapping, Sect. 5.2): left drag paints with the screen-circle brush, middle
// drag sets brush size (vertical) and strength (horizontal), right drag
// selects a rectangle; Alt+left orbits, Shift+left (or Alt+middle) pans, the
// wheel zooms. Edits are strokes on the undo stack; the session is
// snapshotted after each and saved by the autosave worker.
#include <algorithm>
#include <cmath>
#include <fstream>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <nlohmann/json.hpp>

#include "DesktopApp.hpp"
#include "interaction/Pointer.hpp"
#include "interaction/Tools.hpp"

namespace thinvol::app {

namespace {

// The selection's highlight: a translucent yellow, premultiplied.
const glm::vec4 kSelected(0.40f, 0.32f, 0.0f, 0.40f);

double median(std::vector<double> v) {
  if (v.empty()) return -1.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

bool insideView(double x, double y, int w, int h) {
  return x >= 0.0 && y >= 0.0 && x < double(w) && y < double(h);
}

}  // namespace

interaction::ToolSettings DesktopApp::toolSettings() const {
  interaction::ToolSettings t;
  t.tool = interaction::Tool(std::clamp(state_.tool, 0, 4));
  t.sign = state_.sign >= 0 ? +1 : -1;
  t.strength = std::max(0.0, double(state_.strength));
  t.shape = interaction::brushForScreenCircle(thinCamera_.camera(), state_.brushSize);
  return t;
}

void DesktopApp::handleEvents(double dt) {
  const ImGuiIO& io = ImGui::GetIO();
  double cx = 0, cy = 0;
  window_->cursor(cx, cy);
  for (const InputEvent& e : window_->takeEvents()) {
    switch (e.kind) {
      case InputEvent::Kind::Button: {
        if (e.action == GLFW_PRESS && drag_ == Drag::None) {
          // A press over the panel is the panel's (ImGui saw it too).
          if (!insideView(e.x, e.y, viewWidth_, viewHeight_)) break;
          bool alt = e.mods & GLFW_MOD_ALT, shift = e.mods & GLFW_MOD_SHIFT;
          if (e.code == GLFW_MOUSE_BUTTON_LEFT)
            drag_ = alt || state_.context ? Drag::Orbit : shift ? Drag::Pan : Drag::Paint;
          else if (e.code == GLFW_MOUSE_BUTTON_MIDDLE)
            drag_ = alt || shift ? Drag::Pan : Drag::Adjust;
          else if (e.code == GLFW_MOUSE_BUTTON_RIGHT)
            drag_ = state_.context ? Drag::Pan : Drag::Select;
          dragX0_ = lastX_ = e.x;
          dragY0_ = lastY_ = e.y;
          adjustSize0_ = state_.brushSize;
          adjustStrength0_ = state_.strength;
        } else if (e.action == GLFW_RELEASE && drag_ != Drag::None) {
          if (drag_ == Drag::Paint) {
            // The way from the last frame's cursor to the release is painted
            // too: a release often arrives with the last moves in one batch.
            if (insideView(e.x, e.y, viewWidth_, viewHeight_)) paint(lastX_, lastY_, e.x, e.y, dt);
            endStroke();
          }
          if (drag_ == Drag::Select) select({dragX0_, dragY0_, e.x, e.y});
          drag_ = Drag::None;
        }
        break;
      }
      case InputEvent::Kind::Key:
        if (e.action != GLFW_RELEASE && !io.WantTextInput) handleKey(e);
        break;
      case InputEvent::Kind::Scroll:
        if (insideView(cx, cy, viewWidth_, viewHeight_)) {
          activeCamera().zoom(e.y);
          dirty_ = true;
        }
        break;
    }
  }
  double dx = cx - lastX_, dy = cy - lastY_;
  switch (drag_) {
    case Drag::Paint:
      if (insideView(cx, cy, viewWidth_, viewHeight_)) paint(lastX_, lastY_, cx, cy, dt);
      break;
    case Drag::Adjust:
      // Up grows the brush, right strengthens it (the paper's middle drag).
      state_.brushSize =
          float(std::clamp(adjustSize0_ - 0.5 * (cy - dragY0_), double(state_.brushSizeMin),
                           double(state_.brushSizeMax)));
      state_.strength = float(std::clamp(adjustStrength0_ + 0.05 * (cx - dragX0_), 0.0, 20.0));
      break;
    case Drag::Orbit:
      if (dx != 0 || dy != 0) {
        activeCamera().orbit(dx, dy);
        dirty_ = true;
      }
      break;
    case Drag::Pan:
      if (dx != 0 || dy != 0) {
        activeCamera().pan(dx, dy);
        dirty_ = true;
      }
      break;
    default:
      break;
  }
  lastX_ = cx;
  lastY_ = cy;
}

void DesktopApp::handleKey(const InputEvent& e) {
  bool ctrl = e.mods & GLFW_MOD_CONTROL, shift = e.mods & GLFW_MOD_SHIFT;
  if (ctrl) {
    if (e.code == GLFW_KEY_Z) undo(shift);
    if (e.code == GLFW_KEY_Y) undo(true);
    if (e.code == GLFW_KEY_Q) quit_ = true;
    return;
  }
  if (e.action != GLFW_PRESS || e.mods != 0) return;
  PanelActions a;
  switch (e.code) {
    case GLFW_KEY_S:
      a.save = true;
      break;
    case GLFW_KEY_P:
      state_.perspective = !state_.perspective;
      a.viewChanged = true;
      break;
    case GLFW_KEY_B:
      state_.backface = !state_.backface;
      a.viewChanged = true;
      break;
    case GLFW_KEY_C:
      state_.context = !state_.context;
      a.viewChanged = true;
      break;
    case GLFW_KEY_R:
      a.resetCamera = true;
      break;
    case GLFW_KEY_T:
      state_.tool = (state_.tool + 1) % 6;
      break;
    case GLFW_KEY_A:
      state_.annotate = !state_.annotate;
      break;
    case GLFW_KEY_PAGE_UP:  // one layer deeper (away from the viewer)
      a.layerStep = +1;
      break;
    case GLFW_KEY_PAGE_DOWN:
      a.layerStep = -1;
      break;
    default:
      break;
  }
  applyPanel(a);
}

void DesktopApp::applyPanel(const PanelActions& a) {
  if (a.viewChanged) {
    dirty_ = true;
    thinCamera_.setPerspective(state_.perspective);
    contextCamera_.setPerspective(state_.perspective);
    thinCamera_.setInside(state_.backface);
  }
  if (a.resetCamera) {
    activeCamera().reset();
    dirty_ = true;
  }
  if (a.undo) undo(false);
  if (a.redo) undo(true);
  if (a.lengthsChanged) setGlobalLengths();
  if (a.offsetChanged) setOffsets([o = double(state_.offset)](double) { return o; }, false);
  if (a.layerStep != 0) {
    const double d = a.layerStep * double(state_.offsetStep);
    state_.offset += float(d);
    setOffsets([d](double o) { return o + d; }, true);
  }
  // A slider drag on front/back is one stroke, ended when it is let go.
  if (!lengthStroke_.empty() && !ImGui::IsAnyItemActive()) {
    undo_.push(std::move(lengthStroke_));
    lengthStroke_ = {};
    snapshot();
  }
  if (a.expandSelection && selectedCount_ > 0) {
    selection_ =
        interaction::expandSelection(data_.shell, selection_, state_.expandMin, state_.expandMax);
    updateOverlay();
  }
  if (a.clearSelection) {
    selection_.clear();
    updateOverlay();
  }
  if (a.save) {
    auto r = saveNow();
    state_.status = !r.ok()                       ? "save failed: " + r.error().message()
                    : options_.sessionDir.empty() ? std::string("no --session folder: not saved")
                                                  : "saved to " + options_.sessionDir;
  }
}

Result<void> DesktopApp::uploadAll() {
  TV_TRY(renderer_->updateShellVertices(data_.shell, 0, std::uint32_t(data_.shell.vertexCount())));
  // Undo/redo may move vertices: the face normals (fold fallbacks) follow.
  return renderer_->updateShellFaces(data_.shell, 0, std::uint32_t(data_.shell.mesh.faces.size()));
}

void DesktopApp::paint(double x0, double y0, double x1, double y1, double dt) {
  if (state_.context || dt <= 0.0) return;
  const Camera& cam = thinCamera_.camera();
  interaction::ToolSettings tool = toolSettings();
  // A stalled frame must not pour a second of paint at once.
  dt = std::min(dt, 0.1);
  // The cursor moved from (x0, y0) since the last frame: dabs along the way,
  // at most a quarter of the brush radius apart, share the frame's time, so
  // that a slow frame leaves no gaps (the cursor is only sampled per frame).
  double spacing = std::max(1.0, 0.25 * double(state_.brushSize));
  int n = std::max(1, int(std::ceil(std::hypot(x1 - x0, y1 - y0) / spacing)));
  interaction::ChangeSet frameChanges;
  for (int k = 1; k <= n; ++k) {
    double t = double(k) / n;
    interaction::PointerRay ray =
        interaction::pointerFromCursor(cam, x0 + t * (x1 - x0), y0 + t * (y1 - y0));
    auto weights = index_->evaluate(ray, tool.shape);
    frameChanges.merge(interaction::applyTool(data_.shell, weights, tool, dt / n));
  }
  if (frameChanges.empty()) return;
  const interaction::ChangeSet& cs = frameChanges;
  std::uint32_t first = cs.firstVertex(), last = cs.lastVertex();
  if (cs.movedVertices) {
    std::vector<std::uint32_t> moved;
    for (const auto& c : cs.changes) moved.push_back(c.vertex);
    auto region = interaction::frameRegion(data_.shell, moved);
    first = region.front();
    last = region.back();
  }
  auto r = renderer_->updateShellVertices(data_.shell, first, last - first + 1);
  // Moved vertices change the face normals (fold fallbacks), as XR uploads.
  if (r.ok() && cs.movedVertices)
    r = renderer_->updateShellFaces(data_.shell, 0, std::uint32_t(data_.shell.mesh.faces.size()));
  if (!r.ok()) state_.status = r.error().message();
  stroke_.merge(cs);
  dirty_ = true;
}

void DesktopApp::endStroke() {
  if (stroke_.empty()) return;
  undo_.push(std::move(stroke_));
  stroke_ = {};
  snapshot();
}

void DesktopApp::select(const interaction::ScreenRect& rect) {
  // A click (no rectangle to speak of) clears the selection.
  if (std::abs(rect.x1 - rect.x0) < 3.0 && std::abs(rect.y1 - rect.y0) < 3.0)
    selection_.clear();
  else
    selection_ = interaction::selectInRect(data_.shell, thinCamera_.camera(), rect);
  updateOverlay();
}

void DesktopApp::updateOverlay() {
  selectedCount_ = std::size_t(std::count(selection_.begin(), selection_.end(), 1));
  auto& overlay = data_.shell.overlay;
  overlay = baseOverlay_;
  if (selectedCount_ > 0) {
    overlay.resize(data_.shell.vertexCount(), glm::vec4(0.0f));
    for (std::size_t v = 0; v < overlay.size(); ++v)
      if (selection_[v]) overlay[v] = kSelected + (1.0f - kSelected.a) * overlay[v];
  }
  auto r = uploadAll();
  if (!r.ok()) state_.status = r.error().message();
  dirty_ = true;
}

void DesktopApp::undo(bool redo) {
  endStroke();
  bool done = redo ? undo_.redo(data_.shell) : undo_.undo(data_.shell);
  if (!done) return;
  auto r = uploadAll();
  if (!r.ok()) state_.status = r.error().message();
  dirty_ = true;
  snapshot();
}

void DesktopApp::setGlobalLengths() {
  interaction::ChangeSet cs;
  Shell& s = data_.shell;
  for (std::uint32_t v = 0; v < s.vertexCount(); ++v) {
    if (s.front[v] == state_.front && s.back[v] == state_.back) continue;
    const double o = s.offset.empty() ? 0.0 : s.offset[v];
    cs.changes.push_back({v, s.front[v], state_.front, s.back[v], state_.back, s.mesh.curved[v],
                          s.mesh.curved[v], o, o});
    s.front[v] = state_.front;
    s.back[v] = state_.back;
  }
  data_.settings.front = state_.front;
  data_.settings.back = state_.back;
  if (cs.empty()) return;
  lengthStroke_.merge(cs);
  auto r = uploadAll();
  if (!r.ok()) state_.status = r.error().message();
  dirty_ = true;
}

void DesktopApp::setOffsets(const std::function<double(double)>& f, bool ownStroke) {
  interaction::ChangeSet cs = interaction::mapOffsets(data_.shell, f);
  if (cs.empty()) return;
  if (ownStroke) {
    undo_.push(std::move(cs));  // a layer step is one undoable step
    snapshot();
  } else {
    lengthStroke_.merge(cs);  // a slider drag: one stroke, ended when let go
  }
  regionDirty_ = true;  // the sampled slab moved: a streamed volume follows
  auto r = uploadAll();
  if (!r.ok()) state_.status = r.error().message();
  dirty_ = true;
}

void DesktopApp::drawAnnotation() {
  if (!state_.annotate || state_.context) return;
  const Camera& cam = thinCamera_.camera();
  if (!annotatedCamera_ || !(*annotatedCamera_ == cam) || annotatedRenders_ != renders_) {
    if (!annotator_) annotator_ = std::make_unique<ThinViewAnnotator>(data_.shell);
    annotation_ = annotator_->at(cam);
    annotatedCamera_ = cam;
    annotatedRenders_ = renders_;  // vertex moves turn the frames
  }
  const ViewAnnotation& a = annotation_;
  if (!a.valid) return;
  // The labels at the middle of the view's edges, the bar at its bottom left
  // with its length to its right (in the camera's pixels, which are the
  // view's).
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  const float w = float(viewWidth_), h = float(viewHeight_), m = 6.0f;
  auto label = [&](const std::string& t, float x, float y) {
    const ImVec2 size = ImGui::CalcTextSize(t.c_str());
    const ImVec2 p(std::clamp(x - 0.5f * size.x, m, w - size.x - m),
                   std::clamp(y - 0.5f * size.y, m, h - size.y - m));
    dl->AddText(ImVec2(p.x + 1, p.y + 1), IM_COL32(0, 0, 0, 255), t.c_str());
    dl->AddText(p, IM_COL32(255, 255, 255, 255), t.c_str());
  };
  label(a.up, 0.5f * w, 0.0f);
  label(a.down, 0.5f * w, h);
  label(a.left, 0.0f, 0.5f * h);
  label(a.right, w, 0.5f * h);
  const float x0 = 2.0f * m, y1 = h - 2.0f * m, len = float(a.barPixels) * w / float(cam.width);
  dl->AddRectFilled(ImVec2(x0 - 1, y1 - 5), ImVec2(x0 + len + 1, y1 + 1), IM_COL32(0, 0, 0, 255));
  dl->AddRectFilled(ImVec2(x0, y1 - 4), ImVec2(x0 + len, y1), IM_COL32(255, 255, 255, 255));
  char text[32];
  std::snprintf(text, sizeof text, "%g mm", a.barMm);
  const float th = ImGui::CalcTextSize(text).y;
  const ImVec2 at(x0 + len + 2.0f * m, y1 - 2.0f - 0.5f * th);  // right of the bar
  dl->AddText(ImVec2(at.x + 1, at.y + 1), IM_COL32(0, 0, 0, 255), text);
  dl->AddText(at, IM_COL32(255, 255, 255, 255), text);
}

void DesktopApp::drawBrushFeedback() {
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  double cx = 0, cy = 0;
  window_->cursor(cx, cy);
  if (drag_ == Drag::Select) {
    dl->AddRectFilled(ImVec2(float(dragX0_), float(dragY0_)), ImVec2(float(cx), float(cy)),
                      IM_COL32(255, 210, 0, 40));
    dl->AddRect(ImVec2(float(dragX0_), float(dragY0_)), ImVec2(float(cx), float(cy)),
                IM_COL32(255, 210, 0, 255));
    return;
  }
  if (state_.context || !insideView(cx, cy, viewWidth_, viewHeight_)) return;
  // The paper's feedback: a white, inwardly fading circle of the brush's
  // size, with a red (increasing) or blue (decreasing) arc proportional to
  // the strength.
  ImVec2 c{float(cx), float(cy)};
  float r = state_.brushSize;
  for (int i = 0; i < 4; ++i)
    dl->AddCircle(c, r - 2.0f * i, IM_COL32(255, 255, 255, 200 - 45 * i), 48, 1.5f);
  float frac = std::clamp(state_.strength / 20.0f, 0.0f, 1.0f);
  if (frac > 0.0f) {
    const float top = -0.5f * float(M_PI);
    dl->PathArcTo(c, r + 3.0f, top, top + 2.0f * float(M_PI) * frac, 48);
    dl->PathStroke(state_.sign > 0 ? IM_COL32(230, 40, 40, 255) : IM_COL32(40, 90, 230, 255), false,
                   3.0f);
  }
}

void DesktopApp::snapshot() {
  regionDirty_ = true;  // an edit is done: a streamed volume follows the shell
  if (options_.sessionDir.empty()) return;
  {
    std::lock_guard<std::mutex> lock(snapshotMutex_);
    interaction::SessionSettings& st = snapshot_.settings;
    st = data_.settings;
    st.render = currentParams();
    st.render.crop = data_.context.params.crop;  // a selection's box is not a setting
    st.render.preintegrated = data_.thin.params.preintegrated;  // also while in iso or mip
    st.context = state_.context;
    st.camera = thinCamera_.camera();
    st.tool = toolSettings();
    snapshot_.curved = data_.shell.mesh.curved;
    snapshot_.faces = data_.shell.mesh.faces;
    snapshot_.front = data_.shell.front;
    snapshot_.back = data_.shell.back;
    snapshot_.offset = data_.shell.offset;
  }
  if (autosave_) autosave_->markDirty();
}

Result<void> DesktopApp::saveNow() {
  if (options_.sessionDir.empty() || !autosave_) return {};
  snapshot();
  return autosave_->flush();
}

Result<void> DesktopApp::writeDump(const std::string& path) const {
  const Camera& cam = thinCamera_.camera();
  const auto& inst = renderer_->instance();
  nlohmann::json j = {
      {"frames", frames_},
      {"renders", renders_},
      {"view_width", viewWidth_},
      {"view_height", viewHeight_},
      {"panel_width", panelWidth_},
      {"tool", std::string(interaction::toString(interaction::Tool(state_.tool)))},
      {"sign", state_.sign},
      {"strength", state_.strength},
      {"brush_radius_px", state_.brushSize},
      {"brush_angle_deg", toolSettings().shape.angleDegrees},
      {"selected", selectedCount_},
      {"undo_count", undo_.undoCount()},
      {"redo_count", undo_.redoCount()},
      {"context", state_.context},
      {"perspective", state_.perspective},
      {"inside", state_.backface},
      {"mode", std::string(toString(RenderMode(state_.mode)))},
      {"saves", autosave_ ? autosave_->saveCount() : 0},
      {"eye", {cam.eye.x, cam.eye.y, cam.eye.z}},
      {"target", {cam.target.x, cam.target.y, cam.target.z}},
      // Wall time of whole frames (input, panel, copy, present), median, ms:
      // those that re-rendered the view and those that reused it; -1: none.
      {"render_frame_ms_median", median(renderFrameTimes_)},
      {"idle_frame_ms_median", median(frameTimes_)},
      {"gpu_ms_last", gpuMs_},
      {"validation_warnings", inst.warningCount()},
      {"streaming", streamer_ ? streamJson(streamer_->progress()) : nlohmann::json()},
      {"annotation", state_.annotate && annotation_.valid
                         ? nlohmann::json{{"right", annotation_.right},
                                          {"left", annotation_.left},
                                          {"up", annotation_.up},
                                          {"down", annotation_.down},
                                          {"bar_mm", annotation_.barMm}}
                         : nlohmann::json()},
      {"offset", state_.offset},
      // Whole frames (ms): the largest while bricks were missing (after the
      // first, which compiles the pipelines), the median of those that
      // rendered once all were resident (-1: none).
      {"streaming_refining_frame_ms_max", streamer_ ? refiningFrameMax_ : -1.0},
      {"streaming_resident_render_frame_ms_median", median(residentRenderTimes_)},
      {"validation_errors", inst.errorCount()},
  };
  std::ofstream f(path);
  f << j.dump(2) << "\n";
  if (!f) return ioError(path, "cannot write the state dump");
  return {};
}

}  // namespace thinvol::app
