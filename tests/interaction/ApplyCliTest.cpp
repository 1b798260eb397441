// `thinvol apply` as a user runs it: on the demo scroll a stroke changes the
// ray lengths by exactly s·w·Δt with w the spec's brush law (computed here
// from the phantom's M_flat), `apply --session` continues from the result
// (also in place), and every mistake is one error line with exit code 2.
#include <sys/wait.h>

#include <cstdlib>

#include <nlohmann/json.hpp>

#include "SessionTestUtil.hpp"
#include "interaction/Brush.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::test {

namespace {

struct Lengths {
  std::vector<double> front, back;
};

Lengths readCsv(const fs::path& p) {
  Lengths l;
  std::istringstream in(slurp(p));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "vertex,front,back");
  while (std::getline(in, line)) {
    std::size_t a = line.find(','), b = line.find(',', a + 1);
    EXPECT_EQ(std::stoul(line.substr(0, a)), l.front.size());
    l.front.push_back(std::strtod(line.c_str() + a + 1, nullptr));
    l.back.push_back(std::strtod(line.c_str() + b + 1, nullptr));
  }
  return l;
}

class ApplyCli : public CliFixture {};

// One stroke as the strokes file writes it (%.17g: the test's ray is the
// binary's ray exactly).
std::string strokeJson(const char* tool, int sign, double strength, const char* shapeKey,
                       double shape, const glm::dvec3& o, double dt) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                R"({"tool": "%s", "sign": %d, "strength": %.17g, "%s": %.17g, )"
                R"("origin": [%.17g, %.17g, %.17g], "direction": [0, 0, -1], "duration_s": %.17g})",
                tool, sign, strength, shapeKey, shape, o.x, o.y, o.z, dt);
  return buf;
}

const char* kFrontStroke = R"([{"tool": "front", "sign": 1, "strength": 2, "angle_deg": 8,
  "origin": [60.3, 59.8, 40], "direction": [0, 0, -1], "duration_s": 0.5}])";

TEST_F(ApplyCli, DemoStrokeIsTheSpecLawAndSessionsContinue) {
  auto phantom = makePhantom("scroll");
  ASSERT_TRUE(phantom.ok());
  const Shell start = Shell::build(phantom->mesh, phantom->meta.front, phantom->meta.back);
  const std::size_t n = start.vertexCount();

  // The back stroke centred next to a vertex, so that the clamp at 0 shows.
  glm::dvec3 near = start.mesh.flat[0];
  for (const glm::dvec3& p : start.mesh.flat)
    if (glm::length(p - glm::dvec3(61, 60, 0)) < glm::length(near - glm::dvec3(61, 60, 0)))
      near = p;
  const glm::dvec3 o2 = near + glm::dvec3(0.1, 0.05, 5.0), o3(200, 70, 5);
  fs::path s1 = write("s1.json", kFrontStroke);
  fs::path s2 = write("s2.json", "[" + strokeJson("back", -1, 1.0, "radius", 1.5, o2, 3.0) + ",\n" +
                                     strokeJson("vertex", 1, 0.5, "radius", 6.0, o3, 1.0) + "]");
  fs::path out1 = dir / "out1", out2 = dir / "out2";
  RunResult r = run({"apply", "--demo", "scroll", "--mode", "mip", "--strokes", s1.string(),
                     "--out", out1.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("applied 1 strokes"), std::string::npos) << r.out;

  interaction::PointerRay ray1{{60.3, 59.8, 40}, {0, 0, -1}};
  interaction::BrushShape cone;
  cone.angleDegrees = 8;
  Lengths l1 = readCsv(out1 / "ray_lengths.csv");
  ASSERT_EQ(l1.front.size(), n);
  std::size_t touched = 0;
  for (std::size_t v = 0; v < n; ++v) {
    double w = interaction::brushWeight(ray1, cone, start.mesh.flat[v]);
    EXPECT_NEAR(l1.front[v], phantom->meta.front + 2.0 * w * 0.5, 1e-12) << v;
    EXPECT_EQ(l1.back[v], phantom->meta.back) << v;
    touched += w > 0.0;
  }
  EXPECT_GT(touched, 5u);
  EXPECT_NE(r.out.find(std::to_string(touched) + " vertices"), std::string::npos) << r.out;
  nlohmann::json j = nlohmann::json::parse(slurp(out1 / "session.json"));
  EXPECT_EQ(j["inputs"]["demo"], "scroll");
  EXPECT_EQ(j["render"]["mode"], "mip");
  EXPECT_EQ(j["view"]["front"], phantom->meta.front);
  EXPECT_EQ(j["tool"]["tool"], "front");
  EXPECT_EQ(j["tool"]["angle_deg"], 8.0);

  // Continue: back shrinks (clamped at 0), the front stays bit for bit, a
  // vertex stroke moves M_curv along the normals; the render mode is kept.
  r = run({"apply", "--session", out1.string(), "--strokes", s2.string(), "--out", out2.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  Lengths l2 = readCsv(out2 / "ray_lengths.csv");
  interaction::PointerRay ray2{o2, {0, 0, -1}}, ray3{o3, {0, 0, -1}};
  interaction::BrushShape cyl15{interaction::BrushShape::Kind::Cylinder, 2.5, 1.5};
  interaction::BrushShape cyl6{interaction::BrushShape::Kind::Cylinder, 2.5, 6.0};
  auto mesh2 = readMesh(out2 / "curved.ply");
  ASSERT_TRUE(mesh2.ok());
  std::size_t clamped = 0, moved = 0;
  for (std::size_t v = 0; v < n; ++v) {
    EXPECT_EQ(l2.front[v], l1.front[v]) << v;
    double w = interaction::brushWeight(ray2, cyl15, start.mesh.flat[v]);
    EXPECT_NEAR(l2.back[v], std::max(0.0, phantom->meta.back - 1.0 * w * 3.0), 1e-12) << v;
    clamped += l2.back[v] == 0.0;
    double wm = interaction::brushWeight(ray3, cyl6, start.mesh.flat[v]);
    glm::dvec3 want = start.mesh.curved[v] + 0.5 * wm * 1.0 * start.normals[v];
    EXPECT_NEAR(glm::length(mesh2->positions[v] - want), 0.0, 1e-4) << v;
    moved += wm > 0.0;
  }
  EXPECT_GT(clamped, 0u);
  EXPECT_GT(moved, 5u);
  j = nlohmann::json::parse(slurp(out2 / "session.json"));
  EXPECT_EQ(j["render"]["mode"], "mip");
  EXPECT_EQ(j["tool"]["tool"], "vertex");

  // In place (--out == --session): the back tool applies once more.
  r = run({"apply", "--session", out2.string(), "--strokes", s2.string(), "--out", out2.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  Lengths l3 = readCsv(out2 / "ray_lengths.csv");
  for (std::size_t v = 0; v < n; ++v) {
    double w = interaction::brushWeight(ray2, cyl15, start.mesh.flat[v]);
    EXPECT_NEAR(l3.back[v], std::max(0.0, l2.back[v] - 3.0 * w), 1e-12) << v;
  }
  EXPECT_TRUE(interaction::loadSession(out2).ok());
}

TEST_F(ApplyCli, ExportTakesTheSessionsEdits) {
  // A vertex stroke moves M_curv; `export --session` hands the moved surface
  // (OBJ) and the session's lengths (layers) on, not the inputs'.
  auto phantom = makePhantom("scroll");
  ASSERT_TRUE(phantom.ok());
  fs::path strokes =
      write("v.json",
            "[" + strokeJson("vertex", 1, 0.5, "radius", 6.0, glm::dvec3(200, 70, 5), 1.0) + "]");
  fs::path session = dir / "session";
  RunResult r =
      run({"apply", "--demo", "scroll", "--strokes", strokes.string(), "--out", session.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"export", "--session", session.string(), "--format", "obj", "--out",
           (dir / "obj").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  auto exported = readMesh(dir / "obj" / "mesh.obj");
  auto saved = readMesh(session / "curved.ply");
  ASSERT_TRUE(exported.ok() && saved.ok());
  ASSERT_EQ(exported->positions.size(), phantom->mesh.curved.size());
  std::size_t moved = 0;
  for (std::size_t v = 0; v < exported->positions.size(); ++v) {
    EXPECT_NEAR(glm::length(exported->positions[v] - saved->positions[v]), 0.0, 1e-4) << v;
    moved += glm::length(exported->positions[v] - phantom->mesh.curved[v]) > 1e-3;
  }
  EXPECT_GT(moved, 5u);
  r = run({"export", "--session", session.string(), "--layers", "3", "--size", "64", "--out",
           (dir / "layers").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "layers" / "render.png"));
  EXPECT_NE(r.err.find("per-vertex"), std::string::npos) << r.err;
  // The lengths live in the session: --front with --session is refused.
  expectOneErrorLine(run({"export", "--session", session.string(), "--layers", "3", "--front", "2",
                          "--out", (dir / "x").string()}),
                     "--session", "front");
}

TEST_F(ApplyCli, MistakesAreOneErrorLine) {
  fs::path good = write("good.json", kFrontStroke);
  fs::path bad = write("bad.json", R"([{"tool": "front", "sign": 1, "strength": 2,
    "angle_deg": 3, "origin": [0, 0, 1], "direction": [0, 0, -1], "duration_s": 1},
    {"tool": "front", "sign": 0, "strength": 2, "angle_deg": 3, "origin": [0, 0, 1],
     "direction": [0, 0, -1], "duration_s": 1}])");
  fs::path out = dir / "out";
  expectOneErrorLine(
      run({"apply", "--demo", "scroll", "--strokes", bad.string(), "--out", out.string()}),
      bad.string(), "stroke 2: sign: expected 1 or -1");
  expectOneErrorLine(run({"apply", "--demo", "scroll", "--strokes", (dir / "none.json").string(),
                          "--out", out.string()}),
                     (dir / "none.json").string(), "cannot open");
  expectOneErrorLine(run({"apply", "--session", (dir / "nosession").string(), "--strokes",
                          good.string(), "--out", out.string()}),
                     (dir / "nosession").string(), "not a session folder");
  EXPECT_FALSE(fs::exists(out));

  ASSERT_EQ(
      run({"apply", "--demo", "scroll", "--strokes", good.string(), "--out", out.string()}).code,
      0);
  expectOneErrorLine(run({"apply", "--session", out.string(), "--demo", "scroll", "--strokes",
                          good.string(), "--out", out.string()}),
                     "--session", "not both");
  expectOneErrorLine(run({"apply", "--session", out.string(), "--front", "2", "--strokes",
                          good.string(), "--out", out.string()}),
                     "--front", "per-vertex");
  // A damaged session is refused before anything is written.
  std::string csv = slurp(out / "ray_lengths.csv");
  spit(out / "ray_lengths.csv", csv.substr(0, csv.size() / 2));
  expectOneErrorLine(run({"apply", "--session", out.string(), "--strokes", good.string(), "--out",
                          (dir / "out2").string()}),
                     (out / "ray_lengths.csv").string(), "truncated");
  EXPECT_FALSE(fs::exists(dir / "out2"));
}

// Sessions made from files record them and refuse to continue once one of
// them changed.
TEST_F(ApplyCli, FileInputsAreRecordedAndChecked) {
  fs::path demo = dir / "demo", out = dir / "out", strokes = write("s.json", kFrontStroke);
  ASSERT_EQ(run({"demo", "scroll", "--out", demo.string()}).code, 0);
  RunResult r = run({"apply", "--volume", (demo / "volume.nrrd").string(), "--curved",
                     (demo / "curved.obj").string(), "--flat", (demo / "flat.obj").string(),
                     "--front", "4.25", "--back", "2.25",  // the demo's (no meta.json here)
                     "--strokes", strokes.string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json in = nlohmann::json::parse(slurp(out / "session.json"))["inputs"];
  EXPECT_TRUE(in["demo"].is_null());
  EXPECT_EQ(in["volume"]["path"], fs::absolute(demo / "volume.nrrd").lexically_normal().string());
  EXPECT_EQ(in["volume"]["size"], fs::file_size(demo / "volume.nrrd"));
  EXPECT_EQ(in["flat"]["size"], fs::file_size(demo / "flat.obj"));
  r = run({"apply", "--session", out.string(), "--strokes", strokes.string(), "--out",
           (dir / "again").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  // The front stroke applied twice from the files equals twice from the demo.
  fs::path twice = dir / "twice";
  ASSERT_EQ(
      run({"apply", "--demo", "scroll", "--strokes", strokes.string(), "--out", twice.string()})
          .code,
      0);
  ASSERT_EQ(run({"apply", "--session", twice.string(), "--strokes", strokes.string(), "--out",
                 twice.string()})
                .code,
            0);
  Lengths a = readCsv(dir / "again" / "ray_lengths.csv"), b = readCsv(twice / "ray_lengths.csv");
  ASSERT_EQ(a.front.size(), b.front.size());
  for (std::size_t v = 0; v < a.front.size(); ++v) EXPECT_NEAR(a.front[v], b.front[v], 1e-5) << v;

  fs::last_write_time(demo / "flat.obj",
                      fs::last_write_time(demo / "flat.obj") + std::chrono::seconds(2));
  expectOneErrorLine(run({"apply", "--session", out.string(), "--strokes", strokes.string(),
                          "--out", (dir / "x").string()}),
                     (out / "session.json").string(), "changed since the session was saved");
}

}  // namespace

}  // namespace thinvol::test
