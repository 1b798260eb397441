// Scripted mouse and keys (xdotool, real X events through Xvfb) on the real
// window: left drags paint with the screen-circle brush, Ctrl+Z undoes the
// second stroke, a middle drag changes brush size and strength, a right drag
// selects, a panel click switches to the classical view, a resize recreates
// the swapchain, Ctrl+Q quits and the session is saved. Asserted on the saved
// session's ray lengths (changed under the first stroke, nowhere far from
// it, not under the undone one) and on the state dump.
#include <cstdio>
#include <fstream>
#include <sstream>

#include <glm/glm.hpp>

#include "DesktopFixture.hpp"

namespace thinvol::test {
namespace {

std::vector<glm::dvec2> readObjVertices(const fs::path& p) {
  std::vector<glm::dvec2> v;
  std::ifstream f(p);
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream ss(line.substr(2));
    double x, y, z;
    ss >> x >> y >> z;
    v.emplace_back(x, y);
  }
  return v;
}

struct Lengths {
  std::vector<double> front, back;
};
Lengths readLengths(const fs::path& p) {
  Lengths l;
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    unsigned v;
    double a, b;
    if (std::sscanf(line.c_str(), "%u,%lf,%lf", &v, &a, &b) != 3) continue;
    l.front.push_back(a);
    l.back.push_back(b);
  }
  return l;
}

double distanceToSegment(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  glm::dvec2 ab = b - a;
  double t = glm::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab));
}

std::string capture(const std::string& cmd) {
  std::string out;
  FILE* f = popen(cmd.c_str(), "r");
  if (!f) return out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, f)) out += buf;
  pclose(f);
  return out;
}

class DesktopInputTest : public DesktopTest {
 protected:
  std::string window;
  // Ctrl+Q, a clean exit without validation messages; the state dump.
  void quit(Child& app, const fs::path& dump, nlohmann::json& state) {
    ASSERT_TRUE(xdo("key ctrl+q"));
    int code = app.wait(60s);
    std::string err = slurp(dir / "stderr.txt");
    ASSERT_EQ(code, 0) << err;
    expectNoValidation(err);
    state = readJson(dump);
  }
  void move(int x, int y) {
    ASSERT_TRUE(
        xdo("mousemove --window " + window + " " + std::to_string(x) + " " + std::to_string(y)));
  }
  // Press, move in small steps (the app paints every frame while held), release.
  void drag(int button, glm::ivec2 from, glm::ivec2 to) {
    move(from.x, from.y);
    std::this_thread::sleep_for(150ms);
    ASSERT_TRUE(xdo("mousedown " + std::to_string(button)));
    for (int k = 1; k <= 16; ++k) {
      std::this_thread::sleep_for(40ms);
      glm::ivec2 p = from + (to - from) * k / 16;
      move(p.x, p.y);
    }
    std::this_thread::sleep_for(150ms);
    ASSERT_TRUE(xdo("mouseup " + std::to_string(button)));
    std::this_thread::sleep_for(150ms);
  }
};

TEST_F(DesktopInputTest, MouseAndKeysPaintAdjustSelectAndUndo) {
  if (!onPath("xdotool")) GTEST_SKIP() << "xdotool is not installed";
  RunResult demo = run({"demo", "scroll", "--out", (dir / "demo").string()});
  ASSERT_EQ(demo.code, 0) << demo.err;
  auto flat = readObjVertices(dir / "demo" / "flat.obj");
  ASSERT_FALSE(flat.empty());
  glm::dvec2 lo(1e300), hi(-1e300);
  for (auto p : flat) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }

  fs::path session = dir / "session", ready = dir / "ready.json", dump = dir / "state.json";
  const int radius = 10;
  Child app =
      spawn({THINVOL_BINARY, "desktop", "--demo", "scroll", "--fit", "--size", "640",
             "--panel-width", "200", "--brush-radius", std::to_string(radius), "--session",
             session.string(), "--ready-file", ready.string(), "--dump-state", dump.string()},
            dir / "stdout.txt", dir / "stderr.txt");
  // Wait for the first frame (not a blind sleep): the app writes the ready file.
  for (int i = 0; i < 1200 && !fs::exists(ready); ++i) std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(fs::exists(ready)) << slurp(dir / "stderr.txt");
  auto geometry = nlohmann::json::parse(slurp(ready));
  const int W = geometry["view_width"], H = geometry["view_height"];
  ASSERT_EQ(W, 640);
  window = capture("xdotool search --sync --name '^thinvol$' | head -n 1");
  while (!window.empty() && (window.back() == '\n' || window.back() == ' ')) window.pop_back();
  ASSERT_FALSE(window.empty());

  // --fit: pixel (i, j) centre <-> x = x0 + (i + 1/2) w / W, y = y1 - (j + 1/2) h / H.
  auto toPixel = [&](glm::dvec2 p) {
    return glm::dvec2((p.x - lo.x) / (hi.x - lo.x) * W, (hi.y - p.y) / (hi.y - lo.y) * H);
  };
  const int y = H / 2;
  glm::ivec2 a0(100, y), a1(180, y), b0(450, y), b1(530, y);
  drag(1, a0, a1);  // paints
  drag(1, b0, b1);  // paints, then undone
  move(300, y);
  ASSERT_TRUE(xdo("key ctrl+z"));
  std::this_thread::sleep_for(200ms);
  drag(2, {300, H - 5}, {340, H - 45});  // up 40: bigger; right 40: stronger
  drag(3, {250, 5}, {320, H - 5});       // selects
  // The panel takes real clicks: its "context view" checkbox (ImGui's fixed
  // layout: the second row, 17 px into the panel) switches to the classical view.
  move(W + 17, 57);
  std::this_thread::sleep_for(150ms);
  ASSERT_TRUE(xdo("mousedown 1"));
  std::this_thread::sleep_for(150ms);
  ASSERT_TRUE(xdo("mouseup 1"));
  std::this_thread::sleep_for(150ms);
  // A resize recreates the swapchain; the panel keeps its width.
  ASSERT_TRUE(xdo("windowsize " + window + " 900 120"));
  for (int i = 0; i < 100; ++i) std::this_thread::sleep_for(20ms);
  move(300, 60);
  nlohmann::json state;
  quit(app, dump, state);
  if (HasFatalFailure()) return;
  EXPECT_EQ(state["undo_count"], 1) << state.dump();
  EXPECT_EQ(state["redo_count"], 1) << state.dump();
  EXPECT_GT(state["brush_radius_px"].get<double>(), radius + 10.0) << state.dump();
  EXPECT_GT(state["strength"].get<double>(), 3.0) << state.dump();
  EXPECT_GT(state["selected"].get<int>(), 0) << state.dump();
  EXPECT_EQ(state["context"], true) << state.dump();
  EXPECT_EQ(state["view_width"], 700) << state.dump();
  EXPECT_EQ(state["view_height"], 120) << state.dump();
  EXPECT_EQ(state["validation_errors"], 0);
  EXPECT_EQ(state["validation_warnings"], 0);

  auto settings = readJson(session / "session.json");
  const double f0 = settings["view"]["front"], b0v = settings["view"]["back"];
  Lengths l = readLengths(session / "ray_lengths.csv");
  ASSERT_EQ(l.front.size(), flat.size());
  std::size_t under = 0, changedUnder = 0, far = 0, changedFar = 0;
  for (std::size_t v = 0; v < flat.size(); ++v) {
    glm::dvec2 p = toPixel(flat[v]);
    bool changed = l.front[v] != f0 || l.back[v] != b0v;
    double d = distanceToSegment(p, glm::dvec2(a0) + 0.5, glm::dvec2(a1) + 0.5);
    if (d < 0.5 * radius) {
      ++under;
      // Tool "both", sign +: both lengths grew.
      if (l.front[v] > f0 && l.back[v] > b0v) ++changedUnder;
    } else if (d > radius + 2.0) {
      ++far;
      if (changed) ++changedFar;
    }
  }
  EXPECT_GT(under, 20u);
  EXPECT_EQ(changedUnder, under);
  EXPECT_GT(far, flat.size() / 2);
  EXPECT_EQ(changedFar, 0u);  // the undone second stroke included
}

// The slab offset from the keys: Page Up twice, Page Down once is one
// layer (a voxel of the smallest spacing) deeper, three undo steps, saved in
// the session's offset column; the orientation labels and scale bar are on
// by default (the dump reports what they say).
TEST_F(DesktopInputTest, PageKeysStepTheLayerAndTheViewIsAnnotated) {
  if (!onPath("xdotool")) GTEST_SKIP() << "xdotool is not installed";
  fs::path session = dir / "session", ready = dir / "ready.json", dump = dir / "state.json";
  Child app = spawn({THINVOL_BINARY, "desktop", "--demo", "dome", "--fit", "--size", "320",
                     "--panel-width", "200", "--session", session.string(), "--ready-file",
                     ready.string(), "--dump-state", dump.string()},
                    dir / "stdout.txt", dir / "stderr.txt");
  for (int i = 0; i < 1200 && !fs::exists(ready); ++i) std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(fs::exists(ready)) << slurp(dir / "stderr.txt");
  window = capture("xdotool search --sync --name '^thinvol$' | head -n 1");
  while (!window.empty() && (window.back() == '\n' || window.back() == ' ')) window.pop_back();
  ASSERT_FALSE(window.empty());
  move(160, 100);
  for (const char* k : {"Prior", "Prior", "Next"}) {
    ASSERT_TRUE(xdo(std::string("key ") + k));
    std::this_thread::sleep_for(200ms);
  }
  nlohmann::json state;
  quit(app, dump, state);
  if (HasFatalFailure()) return;
  const double spacing = 0.5;  // the dome phantom's
  EXPECT_NEAR(state["offset"].get<double>(), spacing, 1e-6) << state.dump();
  EXPECT_EQ(state["undo_count"], 3) << state.dump();
  ASSERT_TRUE(state["annotation"].is_object()) << state.dump();
  EXPECT_EQ(state["annotation"]["right"].get<std::string>().empty(), false) << state.dump();
  EXPECT_GT(state["annotation"]["bar_mm"].get<double>(), 0.0) << state.dump();
  const std::string csv = slurp(session / "ray_lengths.csv");
  EXPECT_EQ(csv.rfind("vertex,front,back,offset\n0,", 0), 0u) << csv.substr(0, 80);
}

}  // namespace
}  // namespace thinvol::test
