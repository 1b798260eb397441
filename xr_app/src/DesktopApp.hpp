// `thinvol desktop`: the window, the renderer, the panel and the edits of one
// session. DesktopApp.cpp holds the set-up and the frame loop, DesktopEdits.cpp
// what the mouse, the keys and the panel do to the session.
//
// Every frame the renderer writes the 3-D view straight into the swapchain
// image (Renderer::renderFrame with an external image); it re-renders only
// when the frame's inputs changed (camera, render settings, an edit, the
// view's size) and otherwise writes its last image again (renderCount()
// counts renders, for the bench's unchanged-frame check).
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "Commands.hpp"
#include "scene/Annotation.hpp"
#include "DesktopCamera.hpp"
#include "DesktopImGui.hpp"
#include "DesktopReadback.hpp"
#include "DesktopSwapchain.hpp"
#include "DesktopWindow.hpp"
#include "Panel.hpp"
#include "SceneInputs.hpp"
#include "StopSignals.hpp"
#include "Streaming.hpp"
#include "ViewOptions.hpp"
#include "interaction/Brush.hpp"
#include "interaction/Selection.hpp"
#include "interaction/Session.hpp"
#include "interaction/SessionAutosave.hpp"
#include "interaction/UndoStack.hpp"
#include "renderer/Renderer.hpp"

namespace thinvol::app {

struct DesktopOptions {
  int panelWidth = 300;  // pixels, docked right of the view
  bool noPanel = false;
  int frames = 0;  // > 0: exit after this many frames
  std::string screenshot, screenshotWindow, dumpState, readyFile;
  std::string sessionDir;     // empty: nothing is saved
  double brushRadius = 20.0;  // screen-circle radius, pixels
  int device = -1;
  StreamingOptions streaming;  // a streamed volume's budgets
};

// What the app starts from (DesktopCommand loads it).
struct DesktopScene {
  LoadedScene scene;
  Shell shell;
  ResolvedView thin, context;  // the two views' settings and start cameras
  interaction::SessionSettings settings;
};

class DesktopApp {
 public:
  static Result<std::unique_ptr<DesktopApp>> create(DesktopScene scene,
                                                    const DesktopOptions& options,
                                                    const GlobalOptions& g);
  ~DesktopApp();
  DesktopApp(const DesktopApp&) = delete;
  DesktopApp& operator=(const DesktopApp&) = delete;

  // The frame loop until --frames, the window closes, Ctrl+Q or a signal;
  // then saves (with --session), writes --screenshot and --dump-state.
  Result<int> run();
  std::size_t renderCount() const { return renders_; }

 private:
  DesktopApp(DesktopScene scene, const DesktopOptions& options, const GlobalOptions& g);
  Result<void> init();
  Result<int> runLoop();
  // One frame: input, panel, render if dirty, present. False: nothing drawn
  // (minimised or the swapchain was recreated).
  Result<bool> frame(bool readBack);
  void layout(int fbWidth, int fbHeight);
  // The view into the acquired image (rendered or reused), in one submission
  // that waits on the acquire.
  Result<bool> renderView(DesktopSwapchain::Frame& f);
  RenderParams currentParams() const;
  // Uploads what arrived, renews the region after an edit, the panel's line.
  void pumpStream();
  DesktopCamera& activeCamera() { return state_.context ? contextCamera_ : thinCamera_; }

  // DesktopEdits.cpp
  void handleEvents(double dt);
  void handleKey(const InputEvent& e);
  void applyPanel(const PanelActions& a);
  void paint(double x0, double y0, double x1, double y1, double dt);
  void endStroke();
  void select(const interaction::ScreenRect& rect);
  void updateOverlay();
  void undo(bool redo);
  void setGlobalLengths();
  void drawAnnotation();  // orientation labels and scale bar (PanelState::annotate)
  // Every vertex's offset to f(offset): a slider drag merges into the
  // length stroke, a layer step is its own undo step.
  void setOffsets(const std::function<double(double)>& f, bool ownStroke);
  void drawBrushFeedback();
  Result<void> uploadAll();
  void snapshot();  // the session as it is now, for the autosave worker
  Result<void> saveNow();
  Result<void> writeDump(const std::string& path) const;
  interaction::ToolSettings toolSettings() const;

  DesktopScene data_;
  DesktopOptions options_;
  GlobalOptions g_;
  // Destroyed bottom-up: the ImGui backend, swapchain and surface before the
  // renderer's device and instance.
  std::unique_ptr<StopSignals> signals_;  // first: the handlers outlive the window
  std::unique_ptr<DesktopWindow> window_;
  std::unique_ptr<gpu::Renderer> renderer_;
  // A streamed volume (scene.source): pumped every frame, never waited on;
  // its region follows the shell after each finished edit.
  std::unique_ptr<gpu::VolumeStreamer> streamer_;
  bool regionDirty_ = false;
  std::unique_ptr<ThinViewAnnotator> annotator_;
  std::optional<Camera> annotatedCamera_;
  std::size_t annotatedRenders_ = 0;
  ViewAnnotation annotation_;
  std::optional<Camera> viewsCamera_;  // the camera setViews last saw
  std::chrono::steady_clock::time_point viewsAt_{};
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  std::unique_ptr<DesktopSwapchain> swapchain_;
  std::unique_ptr<DesktopReadback> readback_;
  std::unique_ptr<DesktopImGui> imgui_;
  bool recreate_ = true;

  Panel panel_;
  PanelState state_;
  DesktopCamera thinCamera_, contextCamera_;
  int viewWidth_ = 1, viewHeight_ = 1, panelWidth_ = 0;
  bool dirty_ = true;  // something the view shows changed: no idle wait until it is drawn
  std::size_t renders_ = 0, frames_ = 0;
  double gpuMs_ = -1.0, frameMs_ = 0.0;
  double lastFrameWallMs_ = 0.0;  // the last rendering frame's (the pump's budget)
  std::optional<std::chrono::steady_clock::time_point> lastFrame_;  // paint time steps
  std::vector<double> frameTimes_, renderFrameTimes_;               // ms, for --dump-state medians
  // A streamed volume: the largest frame while bricks were missing, and the
  // rendering frames once every brick was resident (ms).
  double refiningFrameMax_ = 0.0;
  std::vector<double> residentRenderTimes_;

  // Edits.
  std::unique_ptr<interaction::BrushIndex> index_;
  interaction::UndoStack undo_;
  interaction::ChangeSet stroke_, lengthStroke_;
  interaction::SelectionMask selection_;
  std::vector<glm::vec4> baseOverlay_;  // --overlay's map, under the selection's highlight
  std::size_t selectedCount_ = 0;
  enum class Drag { None, Paint, Adjust, Select, Orbit, Pan };
  Drag drag_ = Drag::None;
  double dragX0_ = 0, dragY0_ = 0, lastX_ = 0, lastY_ = 0;
  double adjustSize0_ = 0, adjustStrength0_ = 0;
  bool quit_ = false;

  // Autosave: the worker saves the latest snapshot, taken under the mutex.
  struct Snapshot {
    interaction::SessionSettings settings;
    std::vector<glm::dvec3> curved;
    std::vector<Face> faces;
    std::vector<double> front, back, offset;
  };
  std::mutex snapshotMutex_;
  Snapshot snapshot_;
  std::unique_ptr<interaction::SessionAutosave> autosave_;
  std::size_t saves_ = 0;
};

}  // namespace thinvol::app
