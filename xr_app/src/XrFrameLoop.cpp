#include "XrFrameLoop.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "XrCheck.hpp"
#include "scene/AtomicFile.hpp"

namespace thinvol::app {

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

EyePose toPose(const XrPosef& p) {
  return {{p.position.x, p.position.y, p.position.z},
          glm::dquat(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z)};
}

json poseJson(const EyePose& p) {
  return {
      {"position", {p.position.x, p.position.y, p.position.z}},
      {"orientation_xyzw", {p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w}}};
}

json fovJson(const EyeFov& f) {
  return {{"left", f.left}, {"right", f.right}, {"up", f.up}, {"down", f.down}};
}

json vec3(const glm::dvec3& v) {
  return {v.x, v.y, v.z};
}

// The selection (count, the last drag's rectangle in M_flat's xy, the
// M_curv box; null when none).
json selectionJson(const XrInteraction& inter) {
  const XrSelection& s = inter.selection();
  const auto rect = s.rect();
  const auto box = s.box();
  return {{"select_mode", inter.selectMode()},
          {"count", s.count()},
          {"rect_flat", rect ? json{rect->x, rect->y, rect->z, rect->w} : json(nullptr)},
          {"box", box ? json{{"lo", vec3(box->lo)}, {"hi", vec3(box->hi)}} : json(nullptr)}};
}

json columnMajor(const glm::dmat4& T) {
  json m = json::array();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m.push_back(T[c][r]);
  return m;
}

}  // namespace

XrFrameLoop::XrFrameLoop(XrProgram& program, gpu::Renderer& renderer, XrSwapchains& swapchains,
                         XrInput& input, XrInteraction& interaction, Shell& shell,
                         const RenderParams& params, std::mutex& shellMutex,
                         std::function<void()> onEdit)
    : program_(program),
      renderer_(renderer),
      swapchains_(swapchains),
      input_(input),
      interaction_(interaction),
      shell_(shell),
      feedback_(shell),
      params_(params),
      shellMutex_(shellMutex),
      onEdit_(std::move(onEdit)),
      upload_(renderer.device()) {}

void XrFrameLoop::setMiniatureBox(const glm::dvec3& lo, const glm::dvec3& hi) {
  miniatureBoxLo_ = lo;
  miniatureBoxHi_ = hi;
  miniaturePlace_.reset();
}

std::optional<gpu::Miniature> XrFrameLoop::miniature(XrTime time, const glm::dmat4& T_flat_local) {
  if (!miniatureVisible_ || !miniatureBoxLo_) return std::nullopt;
  if (!stageFloorY_ && program_.stageSpace() != XR_NULL_HANDLE) {
    // STAGE may not be located yet on the first frames: until it is, the
    // floor is 1.6 m below LOCAL, and the miniature is placed again on the
    // frame it is found.
    XrSpaceLocation loc{XR_TYPE_SPACE_LOCATION};
    if (XR_SUCCEEDED(xrLocateSpace(program_.stageSpace(), program_.localSpace(), time, &loc)) &&
        (loc.locationFlags & XR_SPACE_LOCATION_POSITION_VALID_BIT)) {
      stageFloorY_ = loc.pose.position.y;
      miniaturePlace_.reset();
    }
  }
  if (!miniaturePlace_) {
    // Fixed in the room: beside the panel's first place, on the floor.
    glm::dvec3 lo, hi;
    shell_.flatBounds(lo, hi);
    miniaturePlace_ =
        miniaturePlacement(*miniatureBoxLo_, *miniatureBoxHi_, interaction_.initialT_local_flat(),
                           lo, hi, stageFloorY_.value_or(-1.6));
  }
  gpu::Miniature m;
  m.worldFromVolume = T_flat_local * miniaturePlace_->T_local_volume;
  for (int c = 0; c < 4; ++c) m.worldFromVolume[c][3] = c == 3 ? 1.0 : 0.0;  // affine exactly
  // The thin view's settings with the classical view's: M_curv and its
  // overlay drawn, the crop box.
  m.params = params_;
  m.params.drawSurface = true;
  m.params.crop = miniatureCrop_;
  m.pedestal = miniaturePlace_->pedestal;
  m.outline = true;
  return m;
}

Result<XrLoopStats> XrFrameLoop::run(const XrLoopOptions& o) {
  XrLoopStats stats;
  XrTime lastTime = 0;
  Clock::time_point lastWait{};
  bool exitAsked = false;
  XrFrameState lastRendered{XR_TYPE_FRAME_STATE};
  XrInputState lastInput;
  const bool captureEvery = !o.capture.empty() && o.frames <= 0;
  for (;;) {
    program_.pollEvents();
    if (program_.exitRequested()) break;
    if (o.stop && *o.stop && !exitAsked) {
      program_.requestExit();
      exitAsked = true;
      continue;
    }
    if (!program_.running()) {
      // IDLE (before READY or after STOPPING): nothing to submit.
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    XrFrameWaitInfo wait{XR_TYPE_FRAME_WAIT_INFO};
    XrFrameState fs{XR_TYPE_FRAME_STATE};
    CHECK_XR(xrWaitFrame(program_.session(), &wait, &fs));
    const auto now = Clock::now();
    if (lastWait != Clock::time_point{}) {
      lastFrameMs_ = std::chrono::duration<double, std::milli>(now - lastWait).count();
      stats.frameMs.push_back(lastFrameMs_);
    }
    lastWait = now;
    XrFrameBeginInfo begin{XR_TYPE_FRAME_BEGIN_INFO};
    CHECK_XR(xrBeginFrame(program_.session(), &begin));

    const bool focused = program_.state() == XR_SESSION_STATE_FOCUSED;
    XrInputState in = input_.sync(fs.predictedDisplayTime, focused);
    if (inputFilter_) inputFilter_(in);
    const double dt = lastTime ? double(fs.predictedDisplayTime - lastTime) * 1e-9 : 0.0;
    lastTime = fs.predictedDisplayTime;
    {
      std::lock_guard<std::mutex> lock(shellMutex_);
      const auto toolBefore = interaction_.tool();
      const bool grabBefore = interaction_.grabbing();
      const std::size_t strokesBefore = interaction_.strokes();
      const bool selectingBefore = interaction_.selection().dragging();
      XrInteraction::Update u = interaction_.update(in, dt);
      const auto& tool = interaction_.tool();
      if (tool.tool != toolBefore.tool || tool.sign != toolBefore.sign) {
        ++stats.toolChanges;
        if (o.verbose)
          std::fprintf(stderr, "xr: tool %s %s\n",
                       std::string(interaction::toString(tool.tool)).c_str(),
                       tool.sign > 0 ? "+" : "-");
      }
      // -v: what the controllers did, one line each (scripted tests wait on them).
      if (o.verbose) {
        if (interaction_.grabbing() != grabBefore)
          std::fprintf(stderr, "%s\n", interaction_.grabbing() ? "xr: grab" : "xr: grab released");
        if (u.edited() && !paintingReported_) std::fprintf(stderr, "xr: painting\n");
        if (interaction_.strokes() != strokesBefore)
          std::fprintf(stderr, "xr: stroke %zu\n", interaction_.strokes());
        if (interaction_.selection().dragging() != selectingBefore) {
          if (interaction_.selection().dragging())
            std::fprintf(stderr, "xr: selecting\n");
          else
            std::fprintf(stderr, "xr: selection %zu vertices\n", interaction_.selection().count());
        }
      }
      if (u.edited()) paintingReported_ = true;
      if (!interaction_.painting()) paintingReported_ = false;
      // The selection's overlay (this frame's drag, the tablet's expand or
      // clear) is the base the brush feedback draws over.
      const XrSelection::Range sel = interaction_.selection().takeChanged();
      feedback_.setBase(sel.first, sel.count);
      XrBrushFeedback::Range fb = feedback_.update(interaction_.index(), interaction_.pointer(),
                                                   interaction_.tool(), in.trigger);
      // One upload of the union of what the edit and the feedback touched.
      std::uint32_t first = UINT32_MAX, end = 0;
      for (auto [f, c] : {std::pair{u.first, u.count}, std::pair{fb.first, fb.count},
                          std::pair{sel.first, sel.count}})
        if (c > 0) {
          first = std::min(first, f);
          end = std::max(end, f + c);
        }
      if (end > first) TV_TRY(renderer_.updateShellVertices(shell_, first, end - first));
      if (u.movedVertices)
        TV_TRY(renderer_.updateShellFaces(shell_, 0, std::uint32_t(shell_.mesh.faces.size())));
      if (u.edited() && onEdit_) onEdit_();
    }

    // The last frame --frames asks for is the one --capture keeps.
    const bool last = o.frames > 0 && stats.rendered + 1 >= o.frames;
    if (fs.shouldRender) {
      TV_TRY(renderFrame(fs, in, captureEvery || (last && !o.capture.empty()), o, stats));
      ++stats.rendered;
      if (stats.rendered == 1 && o.verbose) std::fprintf(stderr, "xr: first frame rendered\n");
      lastRendered = fs;
      lastInput = in;
    } else {
      // Spec §3: no GPU work for a frame the runtime will not show.
      XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO};
      end.displayTime = fs.predictedDisplayTime;
      end.environmentBlendMode = program_.blendMode();
      CHECK_XR(xrEndFrame(program_.session(), &end));
    }
    ++stats.total;
    if (o.frames > 0 && stats.rendered >= o.frames && !exitAsked) {
      program_.requestExit();
      exitAsked = true;
    }
    if (o.frames > 0 && stats.total > o.frames + 600 && stats.rendered == 0)
      return Error{ErrorCode::Internal, "xr",
                   "the runtime did not ask for a single rendered frame in 600 frames"};
  }
  if (!o.capture.empty() && !captured_.empty())
    TV_TRY(writeCapture(o.capture, lastRendered, lastInput, stats));
  return stats;
}

Result<void> XrFrameLoop::renderFrame(const XrFrameState& fs, const XrInputState& in, bool capture,
                                      const XrLoopOptions&, XrLoopStats& stats) {
  const auto t0 = Clock::now();
  XrViewLocateInfo li{XR_TYPE_VIEW_LOCATE_INFO};
  li.viewConfigurationType = XrProgram::kViewConfig;
  li.displayTime = fs.predictedDisplayTime;
  li.space = program_.localSpace();
  XrViewState vs{XR_TYPE_VIEW_STATE};
  std::uint32_t n = swapchains_.eyes();
  std::vector<XrView> views(n, {XR_TYPE_VIEW});
  CHECK_XR(xrLocateViews(program_.session(), &li, &vs, n, &n, views.data()));
  const XrViewStateFlags need =
      XR_VIEW_STATE_POSITION_VALID_BIT | XR_VIEW_STATE_ORIENTATION_VALID_BIT;

  std::vector<XrCompositionLayerProjectionView> projViews(n);
  std::vector<XrCompositionLayerBaseHeader*> layers;
  XrCompositionLayerProjection layer{XR_TYPE_COMPOSITION_LAYER_PROJECTION};
  if ((vs.viewStateFlags & need) == need) {
    head_ = glm::dvec3(0.0);
    for (const XrView& view : views)
      head_ +=
          glm::dvec3(view.pose.position.x, view.pose.position.y, view.pose.position.z) / double(n);
    const glm::dmat4 T_flat_local = glm::inverse(interaction_.T_local_flat());
    // Both eyes in one multiview frame, written straight into the acquired
    // swapchain images (their contents are discarded: every pixel is written).
    std::vector<EyeRender> eyes;
    gpu::Frame frame{gpu::FrameKind::Thin, {}, params_, true};
    frame.miniature = miniature(fs.predictedDisplayTime, T_flat_local);
    std::vector<gpu::ExternalImage> outputs;
    std::vector<VkImage> targets;
    for (std::uint32_t e = 0; e < n; ++e) {
      const XrFovf& f = views[e].fov;
      eyes.push_back(eyeRender(toPose(views[e].pose),
                               {f.angleLeft, f.angleRight, f.angleUp, f.angleDown}, T_flat_local,
                               swapchains_.width(), swapchains_.height()));
      frame.views.push_back(eyes.back().camera);
      targets.push_back(swapchains_.acquire(e));
      outputs.push_back({targets.back(), swapchains_.format(), swapchains_.width(),
                         swapchains_.height(), 0, VK_IMAGE_LAYOUT_UNDEFINED,
                         VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, true});  // TRANSFER_DST usage
    }
    auto rendered = renderer_.renderFrame(frame, outputs);
    eyeCameras_ = frame.views;
    std::vector<ImageRGBA> captured;
    if (rendered && capture)
      for (std::uint32_t e = 0; e < n; ++e)
        captured.push_back(upload_.readBack(targets[e], swapchains_.format(), swapchains_.width(),
                                            swapchains_.height()));
    if (rendered && mirror_)
      mirror_(targets[0], swapchains_.format(), swapchains_.width(), swapchains_.height());
    for (std::uint32_t e = 0; e < n; ++e) swapchains_.release(e);
    if (!rendered) return rendered.error();
    if (rendered->reused) ++stats.reused;
    if (rendered->gpuMs > 0.0) {
      stats.gpuMs.push_back(rendered->gpuMs);
      lastGpuMs_ = rendered->gpuMs;
    }
    for (std::uint32_t e = 0; e < n; ++e) {
      auto& pv = projViews[e];
      pv = {XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW};
      pv.pose = views[e].pose;
      pv.fov = views[e].fov;
      pv.subImage.swapchain = swapchains_.handle(e);
      pv.subImage.imageRect = {{0, 0}, {swapchains_.width(), swapchains_.height()}};
    }
    layer.space = program_.localSpace();
    layer.viewCount = n;
    layer.views = projViews.data();
    layers.push_back(reinterpret_cast<XrCompositionLayerBaseHeader*>(&layer));
    if (capture) {
      views_ = views;
      eyes_ = std::move(eyes);
      captured_ = std::move(captured);
      lastMiniature_ = frame.miniature;
    }
  }
  for (const auto& extra : extraLayers_) extra(fs.predictedDisplayTime, in, layers);
  lastLayerCount_ = layers.size();
  XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO};
  end.displayTime = fs.predictedDisplayTime;
  end.environmentBlendMode = program_.blendMode();
  end.layerCount = std::uint32_t(layers.size());
  end.layers = layers.data();
  CHECK_XR(xrEndFrame(program_.session(), &end));
  stats.renderMs.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  return {};
}

Result<void> XrFrameLoop::writeCapture(const std::string& dir, const XrFrameState& fs,
                                       const XrInputState& in, const XrLoopStats& stats) const {
  namespace fs_ = std::filesystem;
  std::error_code ec;
  fs_::create_directories(dir, ec);
  if (ec) return ioError(dir, "cannot create the capture folder: " + ec.message());
  const char* names[2] = {"left", "right"};
  json views = json::array();
  for (std::size_t e = 0; e < captured_.size() && e < 2; ++e) {
    TV_TRY(writePng(fs_::path(dir) / (std::string(names[e]) + ".png"), captured_[e]));
    const XrFovf& f = views_[e].fov;
    const EyeRender& er = eyes_[e];
    views.push_back({{"eye", names[e]},
                     {"pose", poseJson(toPose(views_[e].pose))},
                     {"fov_runtime", fovJson({f.angleLeft, f.angleRight, f.angleUp, f.angleDown})},
                     {"fov_rendered", fovJson(er.fov)},
                     {"camera",
                      {{"eye", vec3(er.camera.eye)},
                       {"target", vec3(er.camera.target)},
                       {"up", vec3(er.camera.up)},
                       {"fov", fovJson(er.fov)},
                       {"width", er.camera.width},
                       {"height", er.camera.height}}}});
  }
  const glm::dmat4& T = interaction_.T_local_flat();
  const json m = columnMajor(T), initial = columnMajor(interaction_.initialT_local_flat());
  // The captured frame's miniature: enough to rebuild its gpu::Miniature.
  json mini = {{"visible", lastMiniature_.has_value()}};
  if (lastMiniature_) {
    mini["worldFromVolume_column_major"] = columnMajor(lastMiniature_->worldFromVolume);
    if (miniaturePlace_)
      mini["T_local_volume_column_major"] = columnMajor(miniaturePlace_->T_local_volume);
    if (lastMiniature_->pedestal)
      mini["pedestal"] = {{"lo", vec3(lastMiniature_->pedestal->lo)},
                          {"hi", vec3(lastMiniature_->pedestal->hi)}};
    if (lastMiniature_->params.crop)
      mini["crop"] = {{"lo", vec3(lastMiniature_->params.crop->lo)},
                      {"hi", vec3(lastMiniature_->params.crop->hi)}};
    mini["outline"] = lastMiniature_->outline;
    mini["draw_surface"] = lastMiniature_->params.drawSurface;
  }
  glm::dvec3 lo, hi;
  shell_.flatBounds(lo, hi);
  const glm::dvec3 centre = glm::dvec3(T * glm::dvec4(0.5 * (lo + hi), 1.0));
  json labels = {{"shown", panelLabels_.valid && panelLabelsImage_.width > 0}};
  if (labels["shown"].get<bool>()) {
    TV_TRY(writePng(fs_::path(dir) / "panel_labels.png", panelLabelsImage_));
    const PanelOverlayPlace place = panelOverlayPlace(T, lo, hi);
    labels.update({{"right", panelLabels_.right},
                   {"left", panelLabels_.left},
                   {"up", panelLabels_.up},
                   {"down", panelLabels_.down},
                   {"bar_mm", panelLabels_.barMm},
                   {"bar_pixels", panelLabels_.barPixels},
                   {"width", panelLabelsImage_.width},
                   {"height", panelLabelsImage_.height},
                   {"pose", poseJson(place.pose)},
                   {"size_m", {place.size.x, place.size.y}}});
  }
  const auto& tool = interaction_.tool();
  json hand = json::object();
  if (in.rightAim.valid) hand["right_aim"] = poseJson(in.rightAim.pose);
  if (in.rightGrip.valid) hand["right_grip"] = poseJson(in.rightGrip.pose);
  if (in.leftGrip.valid) hand["left_grip"] = poseJson(in.leftGrip.pose);
  json doc = {{"frames_rendered", stats.rendered},
              {"predicted_display_time_ns", fs.predictedDisplayTime},
              {"swapchain_format", int(swapchains_.format())},
              {"swapchain_srgb", eyeFormatIsSrgb(swapchains_.format())},
              {"views", views},
              {"panel",
               {{"T_local_flat_column_major", m},
                {"initial_T_local_flat_column_major", initial},
                {"centre_local", vec3(centre)},
                {"scale_m_per_mm", glm::length(glm::dvec3(T[0]))},
                {"grabbing", interaction_.grabbing()}}},
              {"tool",
               {{"tool", std::string(interaction::toString(tool.tool))},
                {"sign", tool.sign},
                {"strength", tool.strength},
                {"angle_deg", tool.shape.angleDegrees},
                {"changes", stats.toolChanges}}},
              {"strokes", interaction_.strokes()},
              {"selection", selectionJson(interaction_)},
              {"gpu_ms_last", lastGpuMs_},
              {"layers", lastLayerCount_},
              {"miniature", mini},
              {"panel_labels", labels},
              {"hands", hand}};
  const std::string text = doc.dump(2) + "\n";
  return writeBytesAtomically(fs_::path(dir) / "views.json", text.data(), text.size());
}

}  // namespace thinvol::app
