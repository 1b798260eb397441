// The strokes file of spec §4: strict parsing with one "stroke N: <what>"
// message per mistake, and a replay that is exactly the spec law.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "InteractionTestUtil.hpp"
#include "interaction/Strokes.hpp"

namespace thinvol::test {

namespace {

using interaction::parseStrokes;
using interaction::Stroke;
using interaction::Tool;

const char* kGood = R"([
  {"tool": "front", "sign": 1, "strength": 2, "angle_deg": 2.5,
   "origin": [1, 2, 10], "direction": [0, 0, -1], "duration_s": 0.5},
  {"tool": "smooth", "sign": -1, "strength": 0.25, "radius": 0.75,
   "origin": [0.5, 0.5, 3], "direction": [0.1, 0, -2], "duration_s": 0}
])";

TEST(StrokesTest, ParsesEveryField) {
  auto r = parseStrokes(kGood, "s.json");
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r->size(), 2u);
  const Stroke& a = (*r)[0];
  EXPECT_EQ(a.settings.tool, Tool::Front);
  EXPECT_EQ(a.settings.sign, 1);
  EXPECT_EQ(a.settings.strength, 2.0);
  EXPECT_EQ(a.settings.shape.kind, interaction::BrushShape::Kind::Cone);
  EXPECT_EQ(a.settings.shape.angleDegrees, 2.5);
  EXPECT_EQ(a.ray.origin, glm::dvec3(1, 2, 10));
  EXPECT_EQ(a.ray.direction, glm::dvec3(0, 0, -1));
  EXPECT_EQ(a.durationS, 0.5);
  const Stroke& b = (*r)[1];
  EXPECT_EQ(b.settings.tool, Tool::Smooth);
  EXPECT_EQ(b.settings.sign, -1);
  EXPECT_EQ(b.settings.shape.kind, interaction::BrushShape::Kind::Cylinder);
  EXPECT_EQ(b.settings.shape.radius, 0.75);
  EXPECT_EQ(b.ray.direction, glm::dvec3(0.1, 0, -2));
  for (const char* t : {"back", "both", "vertex"}) {
    std::string one = std::string(R"([{"tool": ")") + t +
                      R"(", "sign": 1, "strength": 1, "angle_deg": 1, "origin": [0,0,1],
                         "direction": [0,0,-1], "duration_s": 1}])";
    EXPECT_TRUE(parseStrokes(one, "s.json").ok()) << t;
  }
  auto empty = parseStrokes("[]", "s.json");
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->empty());
}

// Two strokes, the second with one key set to a JSON value (or removed
// when the value is empty).
std::string withSecond(const std::string& key, const std::string& value) {
  nlohmann::json base = nlohmann::json::parse(R"({"tool": "both", "sign": 1, "strength": 1,
      "angle_deg": 3, "origin": [0, 0, 1], "direction": [0, 0, -1], "duration_s": 1})");
  nlohmann::json second = base;
  second.erase(key);
  std::string text = second.dump();
  if (!value.empty()) text.insert(1, "\"" + key + "\": " + value + (second.empty() ? "" : ", "));
  return "[" + base.dump() + ",\n" + text + "]";
}

void expectError(const std::string& text, const std::string& phrase) {
  auto r = parseStrokes(text, "strokes.json");
  ASSERT_FALSE(r.ok()) << "accepted: " << text;
  std::string m = r.error().message();
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  EXPECT_EQ(m.rfind("strokes.json: ", 0), 0u) << m;
  EXPECT_NE(m.find(phrase), std::string::npos) << m << "\nexpected: " << phrase;
}

TEST(StrokesTest, EachMistakeIsOneLineNamingTheStroke) {
  expectError("[{\"tool\": ", "not valid JSON");
  expectError("{\"tool\": \"front\"}", "expected a JSON list");
  expectError("[1]", "stroke 1: expected an object");
  expectError(withSecond("tool", ""), "stroke 2: missing key 'tool'");
  expectError(withSecond("tool", "\"laser\""), "stroke 2: tool: 'laser' is not one of");
  expectError(withSecond("tool", "3"), "stroke 2: tool: expected a string");
  expectError(withSecond("sign", "2"), "stroke 2: sign: expected 1 or -1");
  expectError(withSecond("sign", "1.0"), "stroke 2: sign: expected 1 or -1");
  expectError(withSecond("sign", ""), "stroke 2: missing key 'sign'");
  expectError(withSecond("strength", "-1"), "stroke 2: strength: must be >= 0");
  expectError(withSecond("strength", "\"fast\""), "stroke 2: strength: expected a number");
  expectError(withSecond("angle_deg", ""), "stroke 2: give exactly one of");
  expectError(withSecond("radius", "2"), "stroke 2: give exactly one of");
  expectError(withSecond("angle_deg", "90"), "stroke 2: angle_deg: must lie in (0, 90)");
  expectError(withSecond("angle_deg", "0"), "stroke 2: angle_deg: must lie in (0, 90)");
  expectError(withSecond("origin", "[1, 2]"), "stroke 2: origin: expected [x, y, z]");
  expectError(withSecond("origin", "[1, 2, \"z\"]"), "stroke 2: origin: expected a number");
  expectError(withSecond("direction", "[0, 0, 0]"), "stroke 2: direction: must not be zero");
  expectError(withSecond("duration_s", "-0.5"), "stroke 2: duration_s: must lie in 0 .. 3600");
  expectError(withSecond("duration_s", "1e999"), "not valid JSON");  // JSON has no inf
  expectError(withSecond("pressure", "0.5"), "stroke 2: unknown key 'pressure'");
  // A cylinder with a bad radius.
  std::string cyl = withSecond("angle_deg", "");
  cyl.insert(cyl.rfind('}'), ",\"radius\": 0");
  expectError(cyl, "stroke 2: radius: must lie in (0, 1e6] mm");
}

TEST(StrokesTest, MissingFileIsOneError) {
  auto r = interaction::readStrokesFile("/nonexistent/strokes.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("/nonexistent/strokes.json"), std::string::npos);
}

// Replaying a ray-length stroke changes each vertex by exactly s·w·Δt with w
// the brush law on M_flat; strokes apply in order (clamping makes order
// visible); a vertex stroke moves M_curv along the normals it started with.
TEST(StrokesTest, ReplayIsTheSpecLaw) {
  Shell shell = bumpyShell(60, 40, 3.0, 2.0, 1.0, 1.0);
  const Shell before = shell;
  interaction::BrushIndex index(shell.mesh.flat);
  auto strokes = parseStrokes(R"([
    {"tool": "front", "sign": -1, "strength": 4, "angle_deg": 10,
     "origin": [1.5, 1.0, 3], "direction": [0, 0, -1], "duration_s": 0.5},
    {"tool": "both", "sign": 1, "strength": 0.5, "radius": 0.4,
     "origin": [1.6, 1.1, 3], "direction": [0.2, 0, -1], "duration_s": 0.75},
    {"tool": "vertex", "sign": 1, "strength": 0.1, "radius": 0.3,
     "origin": [0.8, 0.6, 2], "direction": [0, 0, -1], "duration_s": 1}
  ])",
                              "s.json");
  ASSERT_TRUE(strokes.ok()) << strokes.error().message();
  auto r = interaction::replayStrokes(shell, index, *strokes);
  EXPECT_EQ(r.strokes, 3u);

  std::size_t touched = 0;
  for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
    const glm::dvec3& p = before.mesh.flat[v];
    double w[3];
    for (int i = 0; i < 3; ++i)
      w[i] = interaction::brushWeight((*strokes)[i].ray, (*strokes)[i].settings.shape, p);
    double f = std::max(0.0, before.front[v] - 4.0 * w[0] * 0.5);  // clamps at 0 first
    f = std::max(0.0, f + 0.5 * w[1] * 0.75);
    double b = std::max(0.0, before.back[v] + 0.5 * w[1] * 0.75);
    EXPECT_NEAR(shell.front[v], f, 1e-12) << v;
    EXPECT_NEAR(shell.back[v], b, 1e-12) << v;
    glm::dvec3 c = before.mesh.curved[v] + 0.1 * w[2] * 1.0 * before.normals[v];
    EXPECT_NEAR(glm::length(shell.mesh.curved[v] - c), 0.0, 1e-12) << v;
    if (w[0] > 0 || w[1] > 0 || w[2] > 0) ++touched;
  }
  EXPECT_GT(touched, 20u);
  EXPECT_EQ(r.verticesTouched, touched);
  // Some fronts hit the clamp (4 · 0.5 = 2 > 1 at the centre).
  EXPECT_GT(std::count(shell.front.begin(), shell.front.end(), 0.0) +
                std::count_if(shell.front.begin(), shell.front.end(),
                              [](double x) { return x > 0.0 && x < 0.5; }),
            0);
  // Frames follow the moved vertices exactly.
  EXPECT_TRUE(shellsIdentical(shell, fullyRecomputed(shell)));
}

}  // namespace

}  // namespace thinvol::test
