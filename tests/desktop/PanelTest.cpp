// The panel in a bare Dear ImGui context — no window, no GPU backend — as
// the XR tablet will host it: it draws, reports nothing unasked, and a click
// fed through ImGuiIO toggles a setting and reports the view as changed.
#include <gtest/gtest.h>
#include <imgui.h>

#include "Panel.hpp"

namespace thinvol::app {
namespace {

class PanelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(300, 600);
    io.DeltaTime = 1.0f / 60.0f;
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);  // builds the atlas
  }
  void TearDown() override { ImGui::DestroyContext(); }
  PanelActions frame(PanelState& s, ImVec2 mouse, bool down) {
    ImGuiIO& io = ImGui::GetIO();
    io.MousePos = mouse;
    io.MouseDown[0] = down;
    ImGui::NewFrame();
    PanelActions a = panel.draw(s, 0, 0, 300, 600);
    ImGui::Render();
    return a;
  }
  Panel panel;
};

TEST_F(PanelTest, DrawsAndReportsNothingUnasked) {
  PanelState s;
  s.vertexCount = 100;
  PanelActions a = frame(s, ImVec2(-1, -1), false);
  EXPECT_FALSE(a.undo || a.redo || a.save || a.viewChanged || a.lengthsChanged ||
               a.expandSelection || a.clearSelection || a.resetCamera);
  ImDrawData* d = ImGui::GetDrawData();
  ASSERT_NE(d, nullptr);
  EXPECT_GT(d->TotalVtxCount, 1000);  // every widget drew something
  EXPECT_EQ(s.mode, 0);
  EXPECT_FALSE(s.context);
}

TEST_F(PanelTest, AClickOnContextViewTogglesIt) {
  PanelState s;
  // ImGui's fixed layout: the "context view" checkbox is on the second row.
  const ImVec2 box(17, 57);
  frame(s, box, false);  // hover
  frame(s, box, true);   // press
  PanelActions a = frame(s, box, false);
  EXPECT_TRUE(s.context);
  EXPECT_TRUE(a.viewChanged);
  // Drawn from the state each frame: a second click turns it off again.
  frame(s, box, true);
  a = frame(s, box, false);
  EXPECT_FALSE(s.context);
  EXPECT_TRUE(a.viewChanged);
}

}  // namespace
}  // namespace thinvol::app
