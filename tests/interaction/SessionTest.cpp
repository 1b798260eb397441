// Session folders (spec §4): a save/load round trip keeps every setting and
// the ray lengths bit for bit; corrupt, truncated, mixed and stale sessions
// are refused with one clear line; an interrupted save is completed or
// discarded, never half-loaded.
#include <nlohmann/json.hpp>

#include "SessionTestUtil.hpp"

namespace thinvol::test {

namespace {

using interaction::loadSession;
using interaction::restoreShell;
using interaction::saveSession;
using interaction::SessionData;
using interaction::SessionSettings;
using nlohmann::json;

void expectSameSettings(const SessionSettings& a, const SessionSettings& b) {
  EXPECT_EQ(a.inputs, b.inputs);
  const RenderParams &ra = a.render, &rb = b.render;
  EXPECT_EQ(ra.mode, rb.mode);
  EXPECT_TRUE(sameBits(ra.tfMin, rb.tfMin));
  EXPECT_TRUE(sameBits(ra.tfMax, rb.tfMax));
  EXPECT_TRUE(sameBits(ra.iso, rb.iso));
  EXPECT_TRUE(sameBits(ra.stepVoxels, rb.stepVoxels));
  EXPECT_TRUE(sameBits(ra.opacityScale, rb.opacityScale));
  EXPECT_TRUE(sameBits(ra.earlyTerminationAlpha, rb.earlyTerminationAlpha));
  EXPECT_EQ(ra.isoRefinement, rb.isoRefinement);
  EXPECT_EQ(ra.drawSurface, rb.drawSurface);
  EXPECT_EQ(ra.preintegrated, rb.preintegrated);
  EXPECT_EQ(ra.constantThickness, rb.constantThickness);
  EXPECT_EQ(ra.emptySpaceSkipping, rb.emptySpaceSkipping);
  EXPECT_EQ(ra.wireframe, rb.wireframe);
  EXPECT_EQ(a.overlay, b.overlay);
  ASSERT_EQ(ra.crop.has_value(), rb.crop.has_value());
  if (ra.crop) {
    EXPECT_TRUE(sameBits(ra.crop->lo, rb.crop->lo));
    EXPECT_TRUE(sameBits(ra.crop->hi, rb.crop->hi));
  }
  EXPECT_TRUE(sameBits(a.front, b.front));
  EXPECT_TRUE(sameBits(a.back, b.back));
  EXPECT_EQ(a.context, b.context);
  ASSERT_EQ(a.camera.has_value(), b.camera.has_value());
  if (a.camera) {
    const Camera &ca = *a.camera, &cb = *b.camera;
    EXPECT_EQ(ca.kind, cb.kind);
    EXPECT_EQ(ca.width, cb.width);
    EXPECT_EQ(ca.height, cb.height);
    EXPECT_TRUE(sameBits(ca.eye, cb.eye));
    EXPECT_TRUE(sameBits(ca.target, cb.target));
    EXPECT_TRUE(sameBits(ca.up, cb.up));
    EXPECT_TRUE(sameBits(ca.fovYDegrees, cb.fovYDegrees));
    EXPECT_TRUE(sameBits(ca.orthoWidth, cb.orthoWidth));
    EXPECT_TRUE(sameBits(ca.orthoHeight, cb.orthoHeight));
  }
  EXPECT_EQ(a.tool.tool, b.tool.tool);
  EXPECT_EQ(a.tool.sign, b.tool.sign);
  EXPECT_TRUE(sameBits(a.tool.strength, b.tool.strength));
  EXPECT_EQ(a.tool.shape.kind, b.tool.shape.kind);
  EXPECT_TRUE(sameBits(a.tool.shape.angleDegrees, b.tool.shape.angleDegrees));
  EXPECT_TRUE(sameBits(a.tool.shape.radius, b.tool.shape.radius));
}

// One line naming `file`, containing `phrase`.
void expectRejected(const Result<SessionData>& r, const std::string& file,
                    const std::string& phrase) {
  ASSERT_FALSE(r.ok()) << "loaded although " << phrase;
  std::string m = r.error().message();
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  EXPECT_NE(m.find(file), std::string::npos) << m;
  EXPECT_NE(m.find(phrase), std::string::npos) << m;
}

class SessionTest : public ScratchDir {
 protected:
  Shell shell = randomisedShell(24, 17, 7);
  SessionSettings settings = unusualSettings();
  fs::path session() const { return dir / "s"; }
  void save(const fs::path& d, const Shell& s) { ASSERT_TRUE(saveSession(d, settings, s).ok()); }
  // Rewrites session.json through a json edit.
  void editJson(const std::function<void(json&)>& edit) {
    json j = json::parse(slurp(session() / "session.json"));
    edit(j);
    spit(session() / "session.json", j.dump(2));
  }
  // Rewrites ray_lengths.csv and makes session.json vouch for it, so that
  // the parser (not the hash) has to find what is wrong.
  void replaceCsv(const std::string& csv) {
    spit(session() / "ray_lengths.csv", csv);
    editJson([&](json& j) {
      char hex[17];
      std::snprintf(hex, sizeof hex, "%016llx",
                    static_cast<unsigned long long>(interaction::fnv1a64(csv.data(), csv.size())));
      j["files"]["ray_lengths.csv"] = json{{"bytes", csv.size()}, {"fnv1a64", hex}};
    });
  }
};

TEST_F(SessionTest, RoundTripKeepsEverything) {
  settings.inputs.meshSpace = "ras";
  save(session(), shell);
  for (const char* f : {"session.json", "curved.ply", "ray_lengths.csv"})
    EXPECT_TRUE(fs::exists(session() / f)) << f;
  EXPECT_FALSE(fs::exists(session() / "curved.next.ply"));
  EXPECT_FALSE(fs::exists(session() / "ray_lengths.next.csv"));
  EXPECT_EQ(slurp(session() / "ray_lengths.csv").rfind("vertex,front,back\n0,0,", 0), 0u);

  auto data = loadSession(session());
  ASSERT_TRUE(data.ok()) << data.error().message();
  expectSameSettings(settings, data->settings);
  ASSERT_EQ(data->front.size(), shell.vertexCount());
  for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
    ASSERT_TRUE(sameBits(data->front[v], shell.front[v])) << v;
    ASSERT_TRUE(sameBits(data->back[v], shell.back[v])) << v;
    // curved.ply stores float (OpenMesh): exactly the rounded value (by
    // value: the PLY round trip turns -0 into +0).
    ASSERT_EQ(data->curved[v], asFloat(shell.mesh.curved[v])) << v;
  }
  EXPECT_EQ(data->faces, shell.mesh.faces);

  // Restoring on the inputs' mesh: unmoved vertices are exactly the input's,
  // moved ones the stored floats; frames as a fresh build computes them.
  MeshPair inputs = bumpyShell(24, 17).mesh;
  auto restored = restoreShell(*data, inputs, session().string());
  ASSERT_TRUE(restored.ok()) << restored.error().message();
  for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
    glm::dvec3 want = v < 10 ? asFloat(shell.mesh.curved[v]) : inputs.curved[v];
    ASSERT_TRUE(sameBits(restored->mesh.curved[v], want)) << v;
  }
  Shell fresh = Shell::build(restored->mesh, 0.0, 0.0);
  fresh.front = shell.front;
  fresh.back = shell.back;
  EXPECT_TRUE(shellsIdentical(*restored, fresh));

  // Saving again over it (the autosave case) and reading it back.
  shell.front[5] = 1e-300;
  save(session(), shell);
  data = loadSession(session());
  ASSERT_TRUE(data.ok()) << data.error().message();
  EXPECT_TRUE(sameBits(data->front[5], 1e-300));
}

// Session files written before the march options, the wireframe and the
// overlay were stored still load, with the defaults; present, the keys are
// checked like the others.
// Per-vertex slab offsets survive a save and a load bit for bit in a fourth
// column; a session without offsets keeps the three-column file (older
// readers and byte-compared files unchanged).
TEST_F(SessionTest, OffsetsRoundTripInTheirOwnColumn) {
  save(session(), shell);
  const std::string plain = slurp(session() / "ray_lengths.csv");
  EXPECT_EQ(plain.rfind("vertex,front,back\n", 0), 0u);
  for (std::size_t v = 0; v < shell.vertexCount(); ++v)
    shell.offset[v] = (v % 3 == 0 ? -1.0 : 1.0) * (0.1 + 0.37 * double(v) / 7.0);
  save(session(), shell);
  EXPECT_EQ(slurp(session() / "ray_lengths.csv").rfind("vertex,front,back,offset\n", 0), 0u);
  auto data = loadSession(session());
  ASSERT_TRUE(data.ok()) << data.error().message();
  ASSERT_EQ(data->offset.size(), shell.vertexCount());
  for (std::size_t v = 0; v < shell.vertexCount(); ++v)
    ASSERT_TRUE(sameBits(data->offset[v], shell.offset[v])) << v;
  auto restored = restoreShell(*data, bumpyShell(24, 17).mesh, session().string());
  ASSERT_TRUE(restored.ok()) << restored.error().message();
  EXPECT_EQ(restored->offset, shell.offset);
  // A non-finite offset is refused with its line.
  std::string csv = "vertex,front,back,offset\n";
  for (std::size_t v = 0; v < shell.vertexCount(); ++v)
    csv += std::to_string(v) + ",1,1," + (v == 3 ? "nan" : "-0.5") + "\n";
  replaceCsv(csv);
  expectRejected(loadSession(session()), "ray_lengths.csv", "line 5: offset must be finite and within 1e6 mm");
}

TEST_F(SessionTest, OlderFilesWithoutTheRenderOptionsLoadWithDefaults) {
  save(session(), shell);
  json written = json::parse(slurp(session() / "session.json"));
  EXPECT_EQ(written["render"]["preintegrated"], true);
  EXPECT_EQ(written["render"]["constant_thickness"], true);
  EXPECT_EQ(written["render"]["empty_space_skipping"], false);
  EXPECT_EQ(written["render"]["wireframe"], true);
  EXPECT_EQ(written["view"]["overlay"], "crossing");
  editJson([](json& j) {
    for (const char* k :
         {"preintegrated", "constant_thickness", "empty_space_skipping", "wireframe"})
      j["render"].erase(k);
    j["view"].erase("overlay");
  });
  auto old = loadSession(session());
  ASSERT_TRUE(old.ok()) << old.error().message();
  const RenderParams defaults;
  EXPECT_EQ(old->settings.render.preintegrated, defaults.preintegrated);
  EXPECT_EQ(old->settings.render.constantThickness, defaults.constantThickness);
  EXPECT_EQ(old->settings.render.emptySpaceSkipping, defaults.emptySpaceSkipping);
  EXPECT_EQ(old->settings.render.wireframe, defaults.wireframe);
  EXPECT_EQ(old->settings.overlay, "");
  // The other settings are unaffected.
  SessionSettings want = settings;
  want.render.preintegrated = defaults.preintegrated;
  want.render.constantThickness = defaults.constantThickness;
  want.render.emptySpaceSkipping = defaults.emptySpaceSkipping;
  want.render.wireframe = defaults.wireframe;
  want.overlay.clear();
  expectSameSettings(want, old->settings);

  // Sessions from before --mesh-space: LPS.
  editJson([](json& j) { j["inputs"].erase("mesh_space"); });
  auto lps = loadSession(session());
  ASSERT_TRUE(lps.ok()) << lps.error().message();
  EXPECT_EQ(lps->settings.inputs.meshSpace, "lps");
  editJson([](json& j) { j["inputs"]["mesh_space"] = "ijk"; });
  expectRejected(loadSession(session()), "session.json", "inputs.mesh_space");
  editJson([](json& j) { j["inputs"]["mesh_space"] = "lps"; });

  editJson([](json& j) { j["render"]["step_voxels"] = 1e-9; });
  expectRejected(loadSession(session()), "session.json", "render.step_voxels");
  editJson([](json& j) { j["render"]["step_voxels"] = 0.5; });

  editJson([](json& j) { j["render"]["wireframe"] = 1; });
  expectRejected(loadSession(session()), "session.json",
                 "render.wireframe: expected true or false");
  editJson([](json& j) {
    j["render"].erase("wireframe");
    j["render"]["empty_space_skipping"] = "yes";
  });
  expectRejected(loadSession(session()), "session.json", "render.empty_space_skipping");
  editJson([](json& j) {
    j["render"].erase("empty_space_skipping");
    j["view"]["overlay"] = "rainbow";
  });
  expectRejected(loadSession(session()), "session.json", "view.overlay");
  editJson([](json& j) { j["view"]["overlay"] = nullptr; });
  auto none = loadSession(session());
  ASSERT_TRUE(none.ok()) << none.error().message();
  EXPECT_EQ(none->settings.overlay, "");
}

TEST_F(SessionTest, RestoreRefusesAnotherMesh) {
  save(session(), shell);
  auto data = loadSession(session());
  ASSERT_TRUE(data.ok());
  auto fewer = restoreShell(*data, bumpyShell(24, 16).mesh, "S");
  ASSERT_FALSE(fewer.ok());
  EXPECT_NE(fewer.error().message().find("vertices"), std::string::npos);
  MeshPair flipped = bumpyShell(24, 17).mesh;
  std::swap(flipped.faces[3][0], flipped.faces[3][1]);
  auto other = restoreShell(*data, flipped, "S");
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().message().find("face 3"), std::string::npos);
}

TEST_F(SessionTest, CorruptSessionJsonIsRefused) {
  save(session(), shell);
  const std::string good = slurp(session() / "session.json");
  const fs::path sj = session() / "session.json";
  spit(sj, "this is not json {");
  expectRejected(loadSession(session()), "session.json", "not valid JSON");
  spit(sj, good.substr(0, good.size() / 2));
  expectRejected(loadSession(session()), "session.json", "not valid JSON");
  spit(sj, "");
  expectRejected(loadSession(session()), "session.json", "not valid JSON");
  spit(sj, "[1, 2]");
  expectRejected(loadSession(session()), "session.json", "not a thinvol session");

  spit(sj, good);
  editJson([](json& j) { j["version"] = 2; });
  expectRejected(loadSession(session()), "session.json", "version 2");
  spit(sj, good);
  editJson([](json& j) { j["render"].erase("iso"); });
  expectRejected(loadSession(session()), "session.json", "missing key 'render.iso'");
  spit(sj, good);
  editJson([](json& j) { j.erase("files"); });
  expectRejected(loadSession(session()), "session.json", "missing key 'files'");
  spit(sj, good);
  editJson([](json& j) { j["view"]["front"] = "wide"; });
  expectRejected(loadSession(session()), "session.json", "view.front: expected a number");
  spit(sj, good);
  editJson([](json& j) { j["tool"]["tool"] = "laser"; });
  expectRejected(loadSession(session()), "session.json", "tool.tool");
  spit(sj, good);
  editJson([](json& j) { j["files"]["curved.ply"]["fnv1a64"] = "xyz"; });
  expectRejected(loadSession(session()), "session.json", "fnv1a64");

  spit(sj, good);
  EXPECT_TRUE(loadSession(session()).ok());
  fs::remove(sj);
  expectRejected(loadSession(session()), "session.json", "missing");
}

TEST_F(SessionTest, TruncatedOrMixedDataFilesAreRefused) {
  save(session(), shell);
  const fs::path csv = session() / "ray_lengths.csv", ply = session() / "curved.ply";
  const std::string goodCsv = slurp(csv), goodPly = slurp(ply);
  spit(csv, goodCsv.substr(0, goodCsv.size() - 40));
  expectRejected(loadSession(session()), "ray_lengths.csv", "truncated");
  spit(csv, goodCsv);
  spit(ply, goodPly.substr(0, goodPly.size() / 2));
  expectRejected(loadSession(session()), "curved.ply", "truncated");
  spit(ply, goodPly);
  fs::remove(csv);
  expectRejected(loadSession(session()), "ray_lengths.csv", "missing");
  spit(csv, goodCsv);
  ASSERT_TRUE(loadSession(session()).ok());

  // curved.ply from another session of the same size: the hash tells.
  Shell other = shell;
  other.mesh.curved[3].z += 0.5;
  save(dir / "other", other);
  ASSERT_EQ(fs::file_size(dir / "other" / "curved.ply"), goodPly.size());
  fs::copy_file(dir / "other" / "curved.ply", ply, fs::copy_options::overwrite_existing);
  expectRejected(loadSession(session()), "curved.ply", "another save");
  // ... and the same for ray_lengths.csv with a changed value of equal length.
  spit(ply, goodPly);
  std::string changed = goodCsv;
  changed[changed.size() - 2] = changed[changed.size() - 2] == '1' ? '2' : '1';
  spit(csv, changed);
  expectRejected(loadSession(session()), "ray_lengths.csv", "another save");
}

TEST_F(SessionTest, RayLengthsParserIsStrict) {
  save(session(), shell);
  const std::string good = slurp(session() / "ray_lengths.csv");
  std::string body = good.substr(good.find('\n') + 1);
  auto reject = [&](const std::string& csv, const std::string& phrase) {
    replaceCsv(csv);
    expectRejected(loadSession(session()), "ray_lengths.csv", phrase);
  };
  reject("vertex;front;back\n" + body, "header");
  reject("vertex,front,back\n" + body.substr(body.find('\n') + 1), "vertex 1 where vertex 0");
  std::string lastRowGone = good.substr(0, good.rfind('\n', good.size() - 2) + 1);
  reject(lastRowGone, "vertex rows");
  reject(good + std::to_string(shell.vertexCount()) + ",1,1\n", "more rows");
  reject(good.substr(0, good.size() - 1), "line");  // no final newline
  std::string negative = good;
  negative.replace(negative.find("\n1,") + 3, 0, "-");
  reject(negative, "front must lie in 0 .. 1e6 mm");
  std::string nan = "vertex,front,back\n0,nan,1\n" + body.substr(body.find('\n') + 1);
  reject(nan, "line 2: front must lie in 0 .. 1e6 mm");
  std::string huge = "vertex,front,back\n0,1e300,1\n" + body.substr(body.find('\n') + 1);
  reject(huge, "line 2: front must lie in 0 .. 1e6 mm");
  replaceCsv(good);
  EXPECT_TRUE(loadSession(session()).ok());
}

TEST_F(SessionTest, ChangedInputsAreRefused) {
  const fs::path vol = dir / "volume.nrrd", curved = dir / "c.obj", flat = dir / "f.obj";
  spit(vol, std::string(1000, 'v'));
  spit(curved, "curved");
  spit(flat, "flat");
  settings.inputs = {};
  settings.inputs.volume = *interaction::describeInputFile(vol);
  settings.inputs.curved = *interaction::describeInputFile(curved);
  settings.inputs.flat = *interaction::describeInputFile(flat);
  EXPECT_TRUE(fs::path(settings.inputs.volume->path).is_absolute());
  EXPECT_EQ(settings.inputs.volume->size, 1000u);
  save(session(), shell);
  ASSERT_TRUE(loadSession(session()).ok());

  auto mtime = fs::last_write_time(curved);
  fs::last_write_time(curved, mtime + std::chrono::seconds(1));
  expectRejected(loadSession(session()), "session.json",
                 "input curved " + settings.inputs.curved->path + " changed since the session");
  fs::last_write_time(curved, mtime);
  ASSERT_TRUE(loadSession(session()).ok());

  auto vmtime = fs::last_write_time(vol);
  spit(vol, std::string(1001, 'v'));
  fs::last_write_time(vol, vmtime);  // same mtime, other size
  expectRejected(loadSession(session()), "session.json", "size 1001 bytes, was 1000");
  fs::remove(vol);
  expectRejected(loadSession(session()), "session.json", "is missing");
}

TEST_F(SessionTest, RemoteStoresAreKeptByTheirUrl) {
  auto f = interaction::describeInputFile("https://example.org/scans/scroll1.zarr");
  ASSERT_TRUE(f.ok()) << f.error().message();
  EXPECT_EQ(f->path, "https://example.org/scans/scroll1.zarr");
  EXPECT_EQ(f->size, 0u);
  const interaction::SessionInputs before = settings.inputs;
  settings.inputs.demo.clear();
  settings.inputs.volume = *f;
  if (!settings.inputs.curved) {
    const fs::path curved = dir / "curved.obj";
    std::ofstream(curved) << "v 0 0 0\n";
    settings.inputs.curved = *interaction::describeInputFile(curved);
  }
  save(session(), shell);
  auto data = loadSession(session());
  ASSERT_TRUE(data.ok()) << data.error().message();
  ASSERT_TRUE(data->settings.inputs.volume.has_value());
  EXPECT_EQ(data->settings.inputs.volume->path, f->path);
  settings.inputs = before;
}

TEST_F(SessionTest, FolderInputsTrackTheirFiles) {
  fs::create_directories(dir / "slices");
  spit(dir / "slices" / "a.tif", "aaaa");
  spit(dir / "slices" / "b.tif", "bb");
  auto before = interaction::describeInputFile(dir / "slices");
  ASSERT_TRUE(before.ok());
  EXPECT_EQ(before->size, 6u);
  spit(dir / "slices" / "b.tif", "bbb");
  EXPECT_NE(interaction::describeInputFile(dir / "slices")->size, before->size);
  EXPECT_FALSE(interaction::describeInputFile(dir / "nothing-here").ok());
}

// A save interrupted after its commit point is completed by the reader's
// choice of file and by the next save; one interrupted before it leaves the
// previous session.
TEST_F(SessionTest, InterruptedSavesLoadOneCompleteState) {
  Shell a = shell, b = shell;
  for (double& f : b.front) f += 1.0;
  b.mesh.curved[12].z += 0.25;
  save(dir / "a", a);
  save(dir / "b", b);
  auto frontOf = [&](const fs::path& d) {
    auto data = loadSession(d);
    EXPECT_TRUE(data.ok()) << data.error().message();
    return data.ok() ? data->front[1] : -1.0;
  };
  // Killed after writing b's data files, before its session.json: still a.
  fs::copy(dir / "a", dir / "pre");
  fs::copy_file(dir / "b" / "curved.ply", dir / "pre" / "curved.next.ply");
  fs::copy_file(dir / "b" / "ray_lengths.csv", dir / "pre" / "ray_lengths.next.csv");
  EXPECT_EQ(frontOf(dir / "pre"), a.front[1]);
  // Killed after b's session.json, before the renames (or between them): b.
  fs::copy(dir / "pre", dir / "post");
  fs::copy_file(dir / "b" / "session.json", dir / "post" / "session.json",
                fs::copy_options::overwrite_existing);
  EXPECT_EQ(frontOf(dir / "post"), b.front[1]);
  fs::rename(dir / "post" / "curved.next.ply", dir / "post" / "curved.ply");
  EXPECT_EQ(frontOf(dir / "post"), b.front[1]);
  // The next save clears the leftovers in both cases (and stale temp files).
  spit(dir / "pre" / ".session.tmp123-0.json", "{");
  for (const char* d : {"pre", "post"}) {
    save(dir / d, a);
    EXPECT_EQ(frontOf(dir / d), a.front[1]);
    for (const auto& e : fs::directory_iterator(dir / d))
      EXPECT_TRUE(e.path().filename() == "session.json" || e.path().filename() == "curved.ply" ||
                  e.path().filename() == "ray_lengths.csv")
          << e.path();
  }
}

}  // namespace

}  // namespace thinvol::test
