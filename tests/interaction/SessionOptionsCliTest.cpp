// Sessions keep every render option `render` takes: `apply` stores
// --wireframe and --overlay, and a continued session keeps the march options
// (preintegrated, constant thickness, empty-space skipping), the wireframe
// and the overlay unless the command line overrides them.
#include <nlohmann/json.hpp>

#include "SessionTestUtil.hpp"

namespace thinvol::test {

namespace {

using nlohmann::json;

class SessionOptionsCli : public CliFixture {
 protected:
  json session(const fs::path& d) { return json::parse(slurp(d / "session.json")); }
};

const char* kStroke = R"([{"tool": "front", "sign": 1, "strength": 2, "angle_deg": 8,
  "origin": [60.3, 59.8, 40], "direction": [0, 0, -1], "duration_s": 0.5}])";

TEST_F(SessionOptionsCli, ApplyStoresAndContinuesEveryRenderOption) {
  fs::path strokes = write("s.json", kStroke);
  fs::path a = dir / "a", b = dir / "b", c = dir / "c";
  RunResult r = run({"apply", "--demo", "scroll", "--mode", "dvr", "--context", "--wireframe",
                     "--strokes", strokes.string(), "--out", a.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  json ja = session(a);
  EXPECT_EQ(ja["view"]["context"], true);
  EXPECT_EQ(ja["render"]["wireframe"], true);  // stored now
  EXPECT_EQ(ja["render"]["preintegrated"], false);
  EXPECT_EQ(ja["render"]["constant_thickness"], false);
  EXPECT_EQ(ja["render"]["empty_space_skipping"], true);
  EXPECT_TRUE(ja["view"]["overlay"].is_null());

  // The march options as a session written with them holds them (the
  // session.json hashes only the data files, so an edit here is a valid
  // session).
  ja["render"]["preintegrated"] = true;
  ja["render"]["constant_thickness"] = true;
  ja["render"]["empty_space_skipping"] = false;
  ja["view"]["overlay"] = "distortion";
  spit(a / "session.json", ja.dump(2));

  r = run({"apply", "--session", a.string(), "--strokes", strokes.string(), "--out", b.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  json jb = session(b);
  for (const char* k : {"preintegrated", "constant_thickness", "empty_space_skipping", "wireframe"})
    EXPECT_EQ(jb["render"][k], ja["render"][k]) << k;
  EXPECT_EQ(jb["view"]["overlay"], "distortion");
  EXPECT_EQ(jb["view"]["context"], true);

  // A mode without pre-integration drops it; the rest is kept.
  r = run({"apply", "--session", b.string(), "--mode", "mip", "--strokes", strokes.string(),
           "--out", c.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  json jc = session(c);
  EXPECT_EQ(jc["render"]["mode"], "mip");
  EXPECT_EQ(jc["render"]["preintegrated"], false);
  EXPECT_EQ(jc["render"]["constant_thickness"], true);
  EXPECT_EQ(jc["render"]["empty_space_skipping"], false);
  EXPECT_EQ(jc["render"]["wireframe"], true);
  EXPECT_EQ(jc["view"]["overlay"], "distortion");
}

TEST_F(SessionOptionsCli, ApplyStoresTheOverlayOfTheThinView) {
  fs::path strokes = write("s.json", kStroke);
  fs::path a = dir / "a", b = dir / "b", c = dir / "c";
  RunResult r = run({"apply", "--demo", "scroll", "--overlay", "crossing", "--strokes",
                     strokes.string(), "--out", a.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(session(a)["view"]["overlay"], "crossing");
  r = run({"apply", "--session", a.string(), "--strokes", strokes.string(), "--out", b.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(session(b)["view"]["overlay"], "crossing");
  // Given again, the option wins.
  r = run({"apply", "--session", b.string(), "--overlay", "distortion", "--strokes",
           strokes.string(), "--out", c.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(session(c)["view"]["overlay"], "distortion");
}

// config/render.toml holds the march options' defaults; the user's file
// (~/.config/thinvol/render.toml) and --config override them, and a new
// session stores what they said.
TEST_F(SessionOptionsCli, UserConfigOverridesTheMarchDefaults) {
  fs::path strokes = write("s.json", kStroke);
  fs::path home = dir / "home", a = dir / "a", b = dir / "b", c = dir / "c", d = dir / "d";
  fs::create_directories(home / ".config" / "thinvol");
  spit(home / ".config" / "thinvol" / "render.toml",
       "[render]\npreintegrated = true\nempty_space_skipping = false\n");
  fs::path extra = write("extra.toml", "[render]\nconstant_thickness = true\n");
  const std::string savedHome = std::getenv("HOME") ? std::getenv("HOME") : "";
  setenv("HOME", home.c_str(), 1);
  RunResult ra = run({"apply", "--demo", "scroll", "--mode", "dvr", "--strokes", strokes.string(),
                      "--out", a.string()});
  RunResult rb = run({"apply", "--demo", "scroll", "--mode", "dvr", "--config", extra.string(),
                      "--strokes", strokes.string(), "--out", b.string()});
  // Pre-integration is a dvr default only; constant thickness a thin-view one.
  RunResult rc = run({"apply", "--demo", "scroll", "--mode", "mip", "--config", extra.string(),
                      "--context", "--strokes", strokes.string(), "--out", c.string()});
  spit(extra, "[render]\npreintegrated = 1\n");
  RunResult rd = run({"apply", "--demo", "scroll", "--config", extra.string(), "--strokes",
                      strokes.string(), "--out", d.string()});
  setenv("HOME", savedHome.c_str(), 1);
  ASSERT_EQ(ra.code, 0) << ra.err;
  json r = session(a)["render"];
  EXPECT_EQ(r["preintegrated"], true);
  EXPECT_EQ(r["constant_thickness"], false);  // the shipped default
  EXPECT_EQ(r["empty_space_skipping"], false);
  ASSERT_EQ(rb.code, 0) << rb.err;
  r = session(b)["render"];
  EXPECT_EQ(r["preintegrated"], true);
  EXPECT_EQ(r["constant_thickness"], true);
  EXPECT_EQ(r["empty_space_skipping"], false);
  ASSERT_EQ(rc.code, 0) << rc.err;
  r = session(c)["render"];
  EXPECT_EQ(r["preintegrated"], false);
  EXPECT_EQ(r["constant_thickness"], false);
  expectOneErrorLine(rd, extra.string(), "render.preintegrated must be true or false");
  EXPECT_FALSE(fs::exists(d));
}

}  // namespace

}  // namespace thinvol::test
