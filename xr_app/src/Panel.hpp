// The control panel (issue 5 item 4): one Dear ImGui window drawn into the
// current ImGui context and frame, reading and writing a plain state struct.
// It knows nothing of GLFW, swapchains or XR: the desktop window docks it at
// its side, the XR app draws the same panel into the tablet's offscreen image.
// The owner applies what changed (PanelState fields) and what was asked
// (PanelActions) after draw().
#pragma once

#include <cstddef>
#include <string>

namespace thinvol::app {

struct PanelState {
  // Rendering (spec §3). mode: 0 dvr, 1 iso, 2 iso-distance, 3 mip.
  int mode = 0;
  float tfMin = 0.0f, tfMax = 255.0f, iso = 128.0f;
  float valueMin = 0.0f, valueMax = 255.0f;  // the volume's range, for the sliders
  float front = 1.0f, back = 1.0f;           // global ray lengths (set on every vertex)
  float lengthMax = 10.0f;                   // slider range of front/back, mm
  // The slab offset (mm, + away from the viewer): the slider sets it on
  // every vertex; the layer buttons (desktop: Page Up / Page Down) step every
  // vertex's offset by offsetStep (one voxel of the smallest spacing).
  float offset = 0.0f, offsetStep = 1.0f;
  // Orientation labels and the scale bar over the thin view (desktop: on by
  // default, key A).
  bool annotate = true;
  // XR: what the life-size panel's edges point to on M_curv and its scale
  // (one line under that checkbox; empty: not shown).
  std::string orientation;
  float step = 0.5f;                         // voxels of the smallest spacing
  bool context = false;                      // classical view instead of the thin view
  bool cropBox = true;                       // crop the classical view to the selection
  bool perspective = true;
  bool backface = false;  // the inside view (from -z)
  // Tool (spec §4). tool: 0 front, 1 back, 2 both, 3 vertex, 4 smooth, 5 offset.
  int tool = 2;
  int sign = +1;
  float strength = 2.0f;  // mm per second
  // Brush size in the unit the host uses (desktop: screen-circle radius in
  // pixels; XR: cone half-angle in degrees), with its slider range.
  float brushSize = 20.0f, brushSizeMin = 1.0f, brushSizeMax = 200.0f;
  const char* brushSizeUnit = "px";
  // XR only (shown, but disabled, on the desktop): the panel's width in metres.
  bool showPanelWidth = false;
  float panelWidth = 1.0f;
  // Selection. XR only (not drawn on the desktop, whose right drag selects):
  // select mode, where the trigger drags the rectangle instead of painting.
  bool showSelectMode = false, selectMode = false;
  float expandMin = 0.0f, expandMax = 2.0f;
  std::size_t selected = 0, vertexCount = 0;
  // Read-only status.
  bool canUndo = false, canRedo = false;
  std::size_t undoCount = 0;
  bool hasSession = false;
  double frameMs = 0.0, gpuMs = -1.0;
  std::size_t renders = 0;
  std::string status;  // one line: last save, errors
  std::string streaming;  // a streamed volume: resident share, MB/s, pending chunks
};

// What the user asked for this frame (buttons; the owner performs them).
struct PanelActions {
  bool undo = false, redo = false, save = false;
  bool expandSelection = false, clearSelection = false;
  bool resetCamera = false;
  bool lengthsChanged = false;  // the global front/back sliders moved
  bool offsetChanged = false;   // the offset slider moved (set on every vertex)
  int layerStep = 0;            // -1 / +1: step every vertex's offset by offsetStep
  bool viewChanged = false;     // any rendering setting changed
};

class Panel {
 public:
  // Draws the panel as one window filling [x, x + width) x [y, y + height)
  // of the current ImGui display (no title bar, not movable).
  PanelActions draw(PanelState& state, float x, float y, float width, float height);
};

}  // namespace thinvol::app
