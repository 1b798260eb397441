#include "Panel.hpp"

#include <cstdio>

#include <imgui.h>

namespace thinvol::app {

namespace {

// A change of any widget marks the view as changed.
bool changed(bool c, PanelActions& a) {
  a.viewChanged = a.viewChanged || c;
  return c;
}

}  // namespace

PanelActions Panel::draw(PanelState& s, float x, float y, float width, float height) {
  PanelActions a;
  ImGui::SetNextWindowPos(ImVec2(x, y), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(width, height), ImGuiCond_Always);
  ImGui::Begin("thinvol", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoSavedSettings);
  ImGui::PushItemWidth(-90.0f);

  ImGui::TextUnformatted("View");
  static const char* kModes[] = {"dvr", "iso", "iso-distance", "mip"};
  changed(ImGui::Combo("mode", &s.mode, kModes, 4), a);
  changed(ImGui::Checkbox("context view", &s.context), a);
  ImGui::SameLine();
  changed(ImGui::Checkbox("crop box", &s.cropBox), a);
  changed(ImGui::Checkbox("perspective", &s.perspective), a);
  ImGui::SameLine();
  changed(ImGui::Checkbox("inside", &s.backface), a);
  if (ImGui::Button("reset camera")) a.resetCamera = true;
  changed(ImGui::SliderFloat("TF min", &s.tfMin, s.valueMin, s.valueMax), a);
  changed(ImGui::SliderFloat("TF max", &s.tfMax, s.valueMin, s.valueMax), a);
  if (s.tfMax <= s.tfMin) s.tfMax = s.tfMin + 1e-3f * (s.valueMax - s.valueMin);
  changed(ImGui::SliderFloat("iso", &s.iso, s.valueMin, s.valueMax), a);
  changed(ImGui::SliderFloat("step", &s.step, 0.05f, 4.0f, "%.2f vx"), a);
  bool lengths = ImGui::SliderFloat("front", &s.front, 0.0f, s.lengthMax, "%.2f mm");
  lengths = ImGui::SliderFloat("back", &s.back, 0.0f, s.lengthMax, "%.2f mm") || lengths;
  a.lengthsChanged = lengths;

  ImGui::Separator();
  ImGui::TextUnformatted("Brush");
  static const char* kTools[] = {"front", "back", "both", "vertex", "smooth", "offset"};
  ImGui::Combo("tool", &s.tool, kTools, 6);
  ImGui::RadioButton("increase", &s.sign, +1);
  ImGui::SameLine();
  ImGui::RadioButton("decrease", &s.sign, -1);
  ImGui::SliderFloat("strength", &s.strength, 0.0f, 20.0f, "%.2f mm/s");
  char sizeFormat[32];
  std::snprintf(sizeFormat, sizeof sizeFormat, "%%.1f %s", s.brushSizeUnit);
  ImGui::SliderFloat("size", &s.brushSize, s.brushSizeMin, s.brushSizeMax, sizeFormat);
  ImGui::BeginDisabled(!s.canUndo);
  if (ImGui::Button("undo")) a.undo = true;
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!s.canRedo);
  if (ImGui::Button("redo")) a.redo = true;
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!s.hasSession);
  if (ImGui::Button("save")) a.save = true;
  ImGui::EndDisabled();

  ImGui::Separator();
  ImGui::Text("Selection: %zu of %zu vertices", s.selected, s.vertexCount);
  if (s.showSelectMode) ImGui::Checkbox("select mode (trigger drags a rectangle)", &s.selectMode);
  ImGui::DragFloatRange2("expand", &s.expandMin, &s.expandMax, 0.05f, 0.0f, 1000.0f, "%.2f",
                         "%.2f mm");
  ImGui::BeginDisabled(s.selected == 0);
  if (ImGui::Button("expand")) a.expandSelection = true;
  ImGui::SameLine();
  if (ImGui::Button("clear")) a.clearSelection = true;
  ImGui::EndDisabled();
  ImGui::BeginDisabled(!s.showPanelWidth);
  ImGui::SliderFloat("panel width", &s.panelWidth, 0.1f, 5.0f, "%.2f m");
  ImGui::EndDisabled();

  // The slab offset (last, so that the widgets above keep their places).
  ImGui::Separator();
  a.offsetChanged =
      ImGui::SliderFloat("offset", &s.offset, -s.lengthMax, s.lengthMax, "%.2f mm");
  if (ImGui::Button("layer -")) a.layerStep = -1;
  ImGui::SameLine();
  if (ImGui::Button("layer +")) a.layerStep = +1;
  ImGui::SameLine();
  ImGui::Text("%.3f mm a layer", s.offsetStep);
  ImGui::Checkbox("orientation and scale bar", &s.annotate);
  if (s.annotate && !s.orientation.empty()) ImGui::TextWrapped("%s", s.orientation.c_str());

  ImGui::Separator();
  ImGui::Text("frame %.1f ms", s.frameMs);
  if (s.gpuMs >= 0.0) {
    ImGui::SameLine();
    ImGui::Text("GPU %.1f ms", s.gpuMs);
  }
  ImGui::Text("renders %zu, undo %zu", s.renders, s.undoCount);
  if (!s.streaming.empty()) ImGui::TextWrapped("%s", s.streaming.c_str());
  if (!s.status.empty()) ImGui::TextWrapped("%s", s.status.c_str());
  ImGui::PopItemWidth();
  ImGui::End();
  return a;
}

}  // namespace thinvol::app
