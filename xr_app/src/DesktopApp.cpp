#include "DesktopApp.hpp"

#include <csignal>
#include <cstdio>
#include <fstream>

#include <imgui.h>

#include "renderer/VulkanCheck.hpp"

namespace thinvol::app {

namespace {

int modeIndex(RenderMode m) {
  return int(m);  // dvr, iso, iso-distance, mip: the panel's order
}

}  // namespace

DesktopApp::DesktopApp(DesktopScene scene, const DesktopOptions& options, const GlobalOptions& g)
    : data_(std::move(scene)), options_(options), g_(g) {}

DesktopApp::~DesktopApp() {
  // GPU objects of the window before the surface, the surface before the
  // renderer's instance.
  if (swapchain_) swapchain_->waitIdle();
  imgui_.reset();
  readback_.reset();
  swapchain_.reset();
  if (surface_ && renderer_) vkDestroySurfaceKHR(renderer_->instance().handle(), surface_, nullptr);
}

Result<std::unique_ptr<DesktopApp>> DesktopApp::create(DesktopScene scene,
                                                       const DesktopOptions& options,
                                                       const GlobalOptions& g) {
  std::unique_ptr<DesktopApp> app(new DesktopApp(std::move(scene), options, g));
  TV_TRY(app->init());
  return app;
}

Result<void> DesktopApp::init() {
  // From before the window shows: SIGINT/SIGTERM end the loop, which saves.
  signals_ = std::make_unique<StopSignals>();
  const Camera& start = data_.settings.context ? data_.context.camera : data_.thin.camera;
  panelWidth_ = options_.noPanel ? 0 : options_.panelWidth;
  auto window = DesktopWindow::open(start.width + panelWidth_, start.height, "thinvol");
  if (!window) return window.error();
  window_ = std::move(*window);

  gpu::RendererOptions ro;
  ro.instance.extensions = window_->instanceExtensions();
  // The surface is made right after the instance, so that the device can be
  // chosen with a queue family that presents to it.
  ro.instance.createHook = [this](const VkInstanceCreateInfo& info, VkInstance* out) {
    VkResult r = vkCreateInstance(&info, nullptr, out);
    if (r == VK_SUCCESS && window_->createSurface(*out, &surface_) != VK_SUCCESS)
      surface_ = VK_NULL_HANDLE;
    return r;
  };
  ro.device.extensions = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
  ro.device.deviceIndex = options_.device;
  ro.device.queueFamilyFilter = [this](VkPhysicalDevice pd, std::uint32_t family) {
    VkBool32 ok = VK_FALSE;
    return surface_ &&
           vkGetPhysicalDeviceSurfaceSupportKHR(pd, family, surface_, &ok) == VK_SUCCESS &&
           ok == VK_TRUE;
  };
  auto renderer = gpu::Renderer::create(ro);
  if (!renderer) return renderer.error();
  renderer_ = std::move(*renderer);
  if (data_.scene.source) {
    auto so = streamerOptions(options_.streaming);
    if (!so) return so.error();
    *so = interactiveOptions(*so);
    auto s = gpu::VolumeStreamer::create(*renderer_, *data_.scene.source,
                                         interactiveRegion(data_.shell, data_.context.params), *so);
    if (!s) return s.error();
    streamer_ = std::move(*s);
    if (!g_.quiet) printStreamPlan(streamer_->plan(), *data_.scene.source, so->brickSize);
  } else {
    TV_TRY(renderer_->setVolume(data_.scene.volume));
  }
  TV_TRY(renderer_->setShell(data_.shell));
  swapchain_ = std::make_unique<DesktopSwapchain>(renderer_->device(), surface_);
  int fw = 0, fh = 0;
  window_->framebufferSize(fw, fh);
  swapchain_->recreate(std::uint32_t(std::max(fw, 1)), std::uint32_t(std::max(fh, 1)));
  recreate_ = false;
  readback_ = std::make_unique<DesktopReadback>(renderer_->device(), swapchain_->format());
  imgui_ = std::make_unique<DesktopImGui>(*window_, renderer_->device(), *swapchain_);

  const Camera& tc = data_.thin.camera;
  thinCamera_ = DesktopCamera(tc, tc.eye.z < tc.target.z);
  contextCamera_ = DesktopCamera(data_.context.camera);
  index_ = std::make_unique<interaction::BrushIndex>(data_.shell.mesh.flat);
  baseOverlay_ = data_.shell.overlay;

  // The panel starts from the resolved settings.
  const RenderParams& p = data_.thin.params;
  auto [vmin, vmax] = sceneValueRange(data_.scene);
  state_.mode = modeIndex(p.mode);
  state_.tfMin = float(p.tfMin);
  state_.tfMax = float(p.tfMax);
  state_.iso = float(p.iso);
  state_.valueMin = float(std::min(vmin, p.tfMin));
  state_.valueMax = float(std::max(vmax, p.tfMax));
  state_.step = float(p.stepVoxels);
  state_.front = float(data_.settings.front);
  state_.back = float(data_.settings.back);
  state_.offset = data_.shell.offset.empty() ? 0.0f : float(data_.shell.offset[0]);
  state_.offsetStep = float(data_.scene.volume.minSpacing());
  state_.lengthMax = float(std::max({10.0 * data_.scene.volume.minSpacing(),
                                     4.0 * data_.settings.front, 4.0 * data_.settings.back}));
  state_.context = data_.settings.context;
  state_.perspective = data_.thin.camera.kind == Camera::Kind::Perspective;
  state_.backface = thinCamera_.inside();
  const auto& tool = data_.settings.tool;
  state_.tool = int(tool.tool);
  state_.sign = tool.sign;
  state_.strength = float(tool.strength);
  state_.brushSize = float(options_.brushRadius);
  state_.vertexCount = data_.shell.vertexCount();
  state_.hasSession = !options_.sessionDir.empty();

  if (!options_.sessionDir.empty()) {
    snapshot();
    autosave_ = std::make_unique<interaction::SessionAutosave>([this]() -> Result<void> {
      Snapshot s;
      {
        std::lock_guard<std::mutex> lock(snapshotMutex_);
        s = snapshot_;
      }
      return interaction::saveSession(options_.sessionDir, s.settings, s.curved, s.faces, s.front,
                                      s.back, s.offset);
    });
  }
  return {};
}

void DesktopApp::layout(int fbWidth, int fbHeight) {
  // The panel keeps its width while the window leaves the view at least a
  // quarter of it.
  panelWidth_ = options_.noPanel ? 0 : std::min(options_.panelWidth, fbWidth * 3 / 4);
  int w = std::max(1, fbWidth - panelWidth_), h = std::max(1, fbHeight);
  if (w != viewWidth_ || h != viewHeight_) dirty_ = true;
  viewWidth_ = w;
  viewHeight_ = h;
  thinCamera_.resize(w, h);
  contextCamera_.resize(w, h);
}

RenderParams DesktopApp::currentParams() const {
  RenderParams p = state_.context ? data_.context.params : data_.thin.params;
  p.mode = RenderMode(state_.mode);
  p.tfMin = state_.tfMin;
  p.tfMax = state_.tfMax;
  p.iso = state_.iso;
  p.stepVoxels = state_.step;
  if (p.mode != RenderMode::Dvr) p.preintegrated = false;  // kept in the session's settings
  if (state_.context && state_.cropBox && selectedCount_ > 0)
    if (auto box = interaction::selectionBox(data_.shell, selection_)) p.crop = box;
  return p;
}

void DesktopApp::pumpStream() {
  if (!streamer_) return;
  if (regionDirty_ && drag_ == Drag::None) {
    regionDirty_ = false;
    viewsCamera_.reset();  // the new region's requests are ordered again
    if (auto r = streamer_->setRegion(interactiveRegion(data_.shell, data_.context.params)); !r)
      state_.status = r.error().message();
  }
  // What the view sees is read first: renewed when the camera moved (at
  // most every quarter second, while bricks are missing).
  const Camera& cam = activeCamera().camera();
  const auto now = std::chrono::steady_clock::now();
  if ((!viewsCamera_ || !(*viewsCamera_ == cam)) && now - viewsAt_ > std::chrono::milliseconds(250) &&
      !streamer_->progress().complete()) {
    const Camera views[] = {cam};
    streamer_->setViews(views, state_.context);
    viewsCamera_ = cam;
    viewsAt_ = now;
  }
  auto changed = streamer_->pump(interactiveBudgetScale(lastFrameWallMs_));
  if (!changed)
    state_.status = changed.error().message();
  else if (*changed)
    dirty_ = true;
  state_.streaming = streamStatus(streamer_->progress());
}

Result<bool> DesktopApp::renderView(DesktopSwapchain::Frame& f) {
  gpu::Frame frame{state_.context ? gpu::FrameKind::Classical : gpu::FrameKind::Thin,
                   {activeCamera().camera()},
                   currentParams(),
                   true};
  // The view is the image's top-left viewWidth_ x viewHeight_: the external
  // image is given the view's size (the renderer's framebuffer, render area
  // and viewport), the panel pass clears the rest.
  const gpu::ExternalImage out{f.image,
                               swapchain_->format(),
                               viewWidth_,
                               viewHeight_,
                               0,
                               VK_IMAGE_LAYOUT_UNDEFINED,
                               VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                               true};  // TRANSFER_DST usage: idle frames are a copy
  gpu::FrameSync sync;
  sync.waitSemaphores = {swapchain_->acquired()};
  sync.waitStages = {VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT};
  auto st = renderer_->renderFrame(frame, {&out, 1}, sync);
  f.acquireWaited = true;  // submitted (the renderer waits for it), or the app stops
  if (!st) return st.error();
  dirty_ = false;
  if (st->reused) return false;
  ++renders_;
  gpuMs_ = st->gpuMs;
  return true;
}

Result<bool> DesktopApp::frame(bool readBack) {
  auto t0 = std::chrono::steady_clock::now();
  double dt = lastFrame_ ? std::chrono::duration<double>(t0 - *lastFrame_).count() : 0.0;
  lastFrame_ = t0;
  int fw = 0, fh = 0;
  window_->framebufferSize(fw, fh);
  if (fw <= 0 || fh <= 0) return false;  // minimised: no rendering
  VkExtent2D ext = swapchain_->extent();
  if (recreate_ || ext.width != std::uint32_t(fw) || ext.height != std::uint32_t(fh)) {
    swapchain_->recreate(std::uint32_t(fw), std::uint32_t(fh));
    imgui_->setMinImageCount(swapchain_->minImageCount());
    recreate_ = false;
    ext = swapchain_->extent();
  }
  layout(int(ext.width), int(ext.height));

  imgui_->newFrame();
  handleEvents(dt);
  state_.canUndo = undo_.canUndo() || !stroke_.empty();
  state_.canRedo = undo_.canRedo();
  state_.undoCount = undo_.undoCount();
  state_.selected = selectedCount_;
  state_.frameMs = frameMs_;
  state_.gpuMs = gpuMs_;
  state_.renders = renders_;
  if (panelWidth_ > 0) {
    PanelActions a =
        panel_.draw(state_, float(viewWidth_), 0.0f, float(panelWidth_), float(viewHeight_));
    applyPanel(a);
  }
  drawAnnotation();
  drawBrushFeedback();
  pumpStream();
  DesktopSwapchain::Frame f;
  if (!swapchain_->begin(f)) {
    recreate_ = true;
    ImGui::EndFrame();
    return false;
  }
  auto rendered = renderView(f);
  if (!rendered) {
    ImGui::EndFrame();
    return rendered.error();
  }
  const VkExtent2D view{std::uint32_t(viewWidth_), std::uint32_t(viewHeight_)};
  if (readBack && !options_.screenshot.empty()) readback_->recordView(f.cmd, f.image, view);
  const VkRect2D rest{{viewWidth_, 0}, {ext.width - view.width, ext.height}};
  imgui_->render(f.cmd, swapchain_->renderPass(), f.framebuffer, ext, rest);
  if (readBack && !options_.screenshotWindow.empty()) readback_->recordWindow(f.cmd, f.image, ext);
  if (!swapchain_->end(f)) recreate_ = true;
  ++frames_;
  double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  frameMs_ = frames_ == 1 ? ms : 0.9 * frameMs_ + 0.1 * ms;
  // The pump's budget follows the rendering frames (not the first, which
  // compiles the pipelines, nor the cheap reused ones).
  if (*rendered && frames_ > 1) lastFrameWallMs_ = ms;
  auto& times = *rendered ? renderFrameTimes_ : frameTimes_;
  if (times.size() < 100000) times.push_back(ms);  // bounded for long sessions
  if (streamer_) {
    // (The first frame compiles the pipelines: not a refining frame.)
    if (!streamer_->progress().complete()) {
      if (frames_ > 1) refiningFrameMax_ = std::max(refiningFrameMax_, ms);
    }
    else if (*rendered && residentRenderTimes_.size() < 100000)
      residentRenderTimes_.push_back(ms);
  }
  return true;
}

Result<int> DesktopApp::run() {
  try {
    return runLoop();
  } catch (...) {
    // An internal error (a failed Vulkan call) still saves the edits made so
    // far, then goes on to main's one-line report.
    try {
      endStroke();
      (void)saveNow();
    } catch (...) {
    }
    throw;
  }
}

Result<int> DesktopApp::runLoop() {
  bool ready = false, haveShot = false;
  Result<void> failure;
  while (!quit_ && !stopRequested() && !window_->shouldClose()) {
    // Idle (nothing dragged, nothing to re-render): wait for input instead
    // of spinning; scripted runs (--frames) never wait.
    bool idle = drag_ == Drag::None && !dirty_ && options_.frames == 0;
    window_->pollEvents(idle ? 0.05 : 0.0);
    bool lastFrame = options_.frames > 0 && int(frames_) + 1 >= options_.frames;
    const bool shots = !options_.screenshot.empty() || !options_.screenshotWindow.empty();
    auto drawn = frame(lastFrame && shots);
    if (!drawn) {
      failure = drawn.error();
      break;
    }
    if (!*drawn) {
      window_->pollEvents(0.1);
      continue;
    }
    if (lastFrame) haveShot = shots;
    if (!ready && !options_.readyFile.empty()) {
      ready = true;
      std::ofstream(options_.readyFile)
          << "{\"view_width\": " << viewWidth_ << ", \"view_height\": " << viewHeight_
          << ", \"panel_width\": " << panelWidth_ << "}\n";
    }
    if (options_.frames > 0 && int(frames_) >= options_.frames) break;
  }
  endStroke();
  if (!lengthStroke_.empty()) undo_.push(std::move(lengthStroke_));
  // Saved on every exit path, a failed frame included.
  Result<void> saved = saveNow();
  if (failure.ok() && (!options_.screenshot.empty() || !options_.screenshotWindow.empty())) {
    for (int tries = 0; !haveShot && tries < 10; ++tries) {
      auto drawn = frame(true);
      if (!drawn) {
        failure = drawn.error();
        break;
      }
      haveShot = *drawn;
    }
    swapchain_->waitIdle();
    if (haveShot && !options_.screenshot.empty()) {
      TV_TRY(writePng(options_.screenshot, readback_->readBackView()));
      if (!g_.quiet) std::fprintf(stderr, "wrote %s\n", options_.screenshot.c_str());
    }
    if (haveShot && !options_.screenshotWindow.empty()) {
      TV_TRY(writePng(options_.screenshotWindow, readback_->readBackWindow()));
      if (!g_.quiet) std::fprintf(stderr, "wrote %s\n", options_.screenshotWindow.c_str());
    }
  }
  if (!options_.dumpState.empty()) TV_TRY(writeDump(options_.dumpState));
  if (!failure.ok()) return failure.error();
  if (!saved.ok()) return saved.error();
  if (!g_.quiet)
    std::fprintf(stderr, "desktop: %zu frames, %zu renders%s%s\n", frames_, renders_,
                 options_.sessionDir.empty() ? "" : "; session saved to ",
                 options_.sessionDir.c_str());
  return 0;
}

}  // namespace thinvol::app
