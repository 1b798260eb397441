// Inputs that crashed, hung or went through unchecked before the readers
// were guarded (a mutation-fuzzing run's classes): each is one
// `error: <file>: <what>` line with exit 2, quickly, and nothing written.
//   NIfTI: non-finite or singular sform / qform (ITK's VNL called abort());
//   MetaImage: a huge NDims (MetaIO hung), missing ElementType or
//     ElementDataFile, a truncated header (MetaIO printed four lines), a
//     slice pattern naming 10^8 files or with a bad conversion (MetaIO
//     formats it with sprintf), a LIST naming a missing file;
//   PLY: a damaged header keyword (OpenMesh crashed with SIGSEGV), also as a
//     session's curved.ply whose hash was fixed up;
//   OBJ: a vertex OpenMesh cannot read (every later index shifted);
//   numbers: NaN / Inf options, strokes whose results overflow, session
//     fields out of range.
#include <chrono>
#include <cstdint>
#include <cstring>
#include <limits>

#include <nlohmann/json.hpp>

#include "CliTestUtil.hpp"

namespace thinvol::test {

namespace {

using Clock = std::chrono::steady_clock;

// A NIfTI-1 single file: 4x4x4 uint8, qform and sform codes 1, srow the
// identity unless changed.
std::string nifti(const float* srow12, const float* quat6 = nullptr) {
  std::string h(352, '\0');
  auto put = [&](std::size_t at, const void* v, std::size_t n) { std::memcpy(h.data() + at, v, n); };
  const std::int32_t size = 348;
  put(0, &size, 4);
  const std::int16_t dim[8] = {3, 4, 4, 4, 1, 1, 1, 1};
  put(40, dim, sizeof dim);
  const std::int16_t datatype = 2, bitpix = 8, code = 1;
  put(70, &datatype, 2);
  put(72, &bitpix, 2);
  const float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
  put(76, pixdim, sizeof pixdim);
  const float voxOffset = 352.0f, slope = 1.0f;
  put(108, &voxOffset, 4);
  put(112, &slope, 4);
  put(252, &code, 2);
  put(254, &code, 2);
  const float identityQuat[6] = {0, 0, 0, 0, 0, 0};
  put(256, quat6 ? quat6 : identityQuat, 24);
  put(280, srow12, 48);
  put(344, "n+1\0", 4);
  return h + std::string(64, '\0');
}

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

class Hardening : public CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    // A tiny mesh pair for the volume cases, a tiny volume for the mesh cases.
    write("c.obj", "v 0 0 0\nv 3 0 0\nv 0 3 0\nf 1 2 3\n");
    write("f.obj", "v 0 0 0\nv 3 0 0\nv 0 3 0\nf 1 2 3\n");
    write("v.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n" +
                        std::string(64, '\0'));
  }
  // check on a volume (with the tiny meshes) or a mesh (with the tiny volume):
  // one line naming the file and the phrase, well within a few seconds.
  void expectVolumeRefused(const std::string& name, const std::string& content,
                           const std::string& phrase) {
    expectRefused({"check", "--volume", write(name, content).string(), "--curved",
                   (dir / "c.obj").string(), "--flat", (dir / "f.obj").string()},
                  name, phrase);
  }
  void expectMeshRefused(const std::string& name, const std::string& content,
                         const std::string& phrase) {
    const std::string m = write(name, content).string();
    expectRefused({"check", "--volume", (dir / "v.nrrd").string(), "--curved", m, "--flat", m},
                  name, phrase);
  }
  void expectRefused(const std::vector<std::string>& args, const std::string& where,
                     const std::string& phrase) {
    const auto t0 = Clock::now();
    const RunResult r = run(args);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    SCOPED_TRACE(where);
    expectOneErrorLine(r, where, phrase);
    EXPECT_LT(s, 20.0);
  }
};

TEST_F(Hardening, NiftiMatricesAreCheckedBeforeItk) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  float srow[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  EXPECT_NE(run({"check", "--volume", write("ok.nii", nifti(srow)).string(), "--curved",
                 (dir / "c.obj").string(), "--flat", (dir / "f.obj").string()})
                .out.find("dimensions   4 x 4 x 4"),
            std::string::npos);
  srow[0] = nan;
  expectVolumeRefused("sform_nan.nii", nifti(srow), "the sform (srow_x..z) is not finite");
  srow[0] = inf;
  expectVolumeRefused("sform_inf.nii", nifti(srow), "the sform (srow_x..z) is not finite");
  float singular[12] = {1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0};
  expectVolumeRefused("sform_singular.nii", nifti(singular), "the sform (srow_x..z) is singular");
  const float identity[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  const float quat[6] = {nan, 0, 0, 0, 0, 0};
  expectVolumeRefused("qform_nan.nii", nifti(identity, quat), "the qform");
  // vox_offset 1e30: its conversion to a byte offset was undefined (found by
  // fuzz_volume_file).
  std::string far = nifti(identity);
  const float huge = 1e30f;
  std::memcpy(far.data() + 108, &huge, 4);
  expectVolumeRefused("offset.nii", far, "vox_offset is not a number of bytes");
  // A .nii.gz: the header inside the stream.
  const fs::path gz = write("sform.nii", nifti(srow));
  ASSERT_EQ(std::system(("gzip -f " + shellQuote(gz.string())).c_str()), 0);
  expectRefused({"check", "--volume", (dir / "sform.nii.gz").string(), "--curved",
                 (dir / "c.obj").string(), "--flat", (dir / "f.obj").string()},
                "sform.nii.gz", "the sform (srow_x..z) is not finite");
}

TEST_F(Hardening, MetaImageHeadersAreCheckedBeforeMetaIo) {
  const std::string data(64, '\0');
  const std::string head = "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\n";
  expectVolumeRefused("ndims.mha",
                      "ObjectType = Image\nNDims = 99999999999\nDimSize = 4 4 4\nElementType = "
                      "MET_UCHAR\nElementDataFile = LOCAL\n" + data,
                      "NDims = 99999999999: must be 1 to 16");
  expectVolumeRefused("no_type.mha", head + "ElementDataFile = LOCAL\n" + data,
                      "no ElementType line");
  expectVolumeRefused("no_file.mha", head + "ElementType = MET_UCHAR\n", "no ElementDataFile line");
  expectVolumeRefused("cut.mha", "ObjectType = Image\nNDims = 3\nDimSi", "no ElementDataFile line");
  expectVolumeRefused("dims.mha", "ObjectType = Image\nNDims = 3\nDimSize = 4 4\nElementType = "
                                  "MET_UCHAR\nElementDataFile = LOCAL\n" + data,
                      "DimSize has 2 numbers, NDims is 3");
  expectVolumeRefused("many.mhd", head + "ElementType = MET_UCHAR\nElementDataFile = s%03d.raw 1 "
                                         "100000000 1\n",
                      "FIRST LAST STEP must name at most");
  expectVolumeRefused("format.mhd", head + "ElementType = MET_UCHAR\nElementDataFile = s%s%n.raw "
                                           "1 4 1\n",
                      "with one %d");
  // A NUL inside the ElementDataFile line hid the rest of it from MetaIO,
  // which then overflowed a buffer (found by fuzz_volume_file).
  expectVolumeRefused("nul.mhd",
                      head + "ElementType = MET_UCHAR\nElementDataFile = v.r%dw 1 " +
                          std::string(4, '\0') + "2  8 8 2\nEle = v.r%dw 1 2 11\n",
                      "the header holds a control byte (0)");
  // MetaIO read "LOCAL %03d=8 2 ..." as a slice pattern and divided by its
  // step (SIGFPE; found by fuzz_volume_file).
  expectVolumeRefused("local.mha", head + "ElementType = MET_UCHAR\nElementDataFile = LOCAL "
                                          "%03d=8 2 = =>?\n" + data,
                      "ElementDataFile LOCAL takes nothing after it");
  // MetaIO matches keys case-sensitively: it skipped "ElementDaTaFile", read
  // on to the pattern line below and divided by its zero step (SIGFPE; found
  // by fuzz_volume_file).
  expectVolumeRefused("case.mha", head + "ElementType = MET_UCHAR\nElementDaTaFile = LOCAL\n"
                                         "ElementDataFile = v.r%d 2 1 0\n" + data,
                      "the key 'ElementDaTaFile' must be spelled ElementDataFile");
  // MetaIO takes the last of a repeated key: a second NDims hung it (found
  // by fuzz_volume_file).
  expectVolumeRefused("twice.mha", head + "NDims = 399999999999\nElementType = MET_UCHAR\n"
                                          "ElementDataFile = LOCAL\n" + data,
                      "NDims is given twice");
  write("s1.raw", std::string(16, '\0'));
  expectVolumeRefused("gap.mhd", head + "ElementType = MET_UCHAR\nElementDataFile = s%d.raw 1 4 "
                                        "1\n",
                      "slice file 's2.raw' named by the header is missing");
  expectVolumeRefused("list.mhd", head + "ElementType = MET_UCHAR\nElementDataFile = LIST\n"
                                         "s1.raw\nnone.raw\n",
                      "data file 'none.raw' named by the header is missing");
}

// NrrdIO and MetaIO expand a data file pattern with sprintf and the
// header's own format: "s%999999d.raw" overflowed NrrdIO's heap buffer
// (SIGSEGV), "%s%n" would read and write through garbage. A LIST naming one
// small file a thousand times allocated the whole declared volume (1 GB)
// before NrrdIO found the data short.
TEST_F(Hardening, NrrdHeadersAreCheckedBeforeNrrdIo) {
  write("s1.raw", std::string(16, '\0'));
  const std::string head = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n";
  expectVolumeRefused("wide.nhdr", head + "data file: s%999999d.raw 1 4 1\n",
                      "data file pattern 's%999999d.raw 1 4 1': expected NAME%d FIRST LAST STEP "
                      "with one %d");
  expectVolumeRefused("format.nhdr", head + "data file: s%s%n.raw 1 4 1\n", "with one %d");
  expectVolumeRefused("many.nhdr", head + "data file: s%d.raw 1 400000000 1\n",
                      "FIRST LAST STEP must name at most 64 files");
  expectVolumeRefused("gap.nhdr", head + "data file: s%d.raw 1 4 1\n",
                      "slice file 's2.raw' named by the header is missing");
  expectVolumeRefused("sizes.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4\n",
                      "sizes has 2 numbers, dimension is 3");
  expectVolumeRefused("dims.nhdr", "NRRD0004\ntype: uint8\ndimension: 99999999999\nsizes: 4\n",
                      "dimension: 99999999999 must be 1 to 16");
  const std::string thousand = [] {
    std::string names;
    for (int i = 0; i < 1000; ++i) names += "s1.raw\n";
    return names;
  }();
  const std::string shortData =
      "truncated: header declares 1000000000 bytes of voxel data, file holds 16000";
  expectVolumeRefused("list.nhdr",
                      "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1000 1000 1000\nencoding: "
                      "raw\ndata file: LIST\n" + thousand,
                      shortData);
  expectVolumeRefused("list.mhd",
                      "ObjectType = Image\nNDims = 3\nDimSize = 1000 1000 1000\nElementType = "
                      "MET_UCHAR\nElementDataFile = LIST\n" + thousand,
                      shortData);
}

TEST_F(Hardening, MeshHeadersAreCheckedBeforeOpenMesh) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
      "float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n3 0 "
      "0\n0 3 0\n3 0 1 2\n";
  auto damaged = [&](const std::string& from, const std::string& to) {
    std::string s = ply;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  expectMeshRefused("keyword.ply", damaged("element vertex", "elemant vertex"),
                    "header line 3: unknown keyword 'elemant'");
  expectMeshRefused("type.ply", damaged("float x", "flaot x"), "header line 4");
  expectMeshRefused("count.ply", damaged("vertex 3", "vertex 99999999999"),
                    "COUNT at most the file's");
  expectMeshRefused("noxyz.ply", damaged("float z", "float w"), "lacks x, y or z");
  // OpenMesh reads an OFF's counts from the line after the keyword: "OFF 0 0"
  // made it take a face line for the counts and 4294967295 corners (found by
  // fuzz_mesh_file).
  expectMeshRefused("counts.off", "OFF  0 0\n0 33 0\n4294967295 0 0\n0 ",
                    "the counts must follow the OFF keyword on a line of their own");
  // "f\v..." is a face to OpenMesh (it splits at any whitespace), whose
  // corners it then asserted on (abort; found by fuzz_mesh_file).
  expectMeshRefused("vt.obj", "v 0 0 0\nv 3 0 0\nv 0 3 0\nf\v/1 2 3\n",
                    "line 4: a control byte (an OBJ file is text)");
  // OpenMesh reads an OFF's numbers as a stream: a short vertex line shifted
  // every later number until a face count of 4294967295 (OOM; found by
  // fuzz_mesh_file).
  expectMeshRefused("short.off", "OFF\n4 2 0\n00\n33\n0 00   usemtl0`\n3 3 1\n3 0 1 2\n3 1 3 "
                                 "uuuuuuu/uu0\n04294967295\n",
                    "line 3: a vertex line that does not start with three finite numbers");
  expectMeshRefused("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 3 0\nf 1 2 3\n",
                    "line 2: a vertex that is not three finite numbers");
}

TEST_F(Hardening, NumbersMustBeFinite) {
  for (const std::vector<std::string>& o :
       std::vector<std::vector<std::string>>{{"--step", "nan"},
                                             {"--front", "nan"},
                                             {"--iso", "nan"},
                                             {"--offset", "-nan"},
                                             {"--tf-min", "inf"},
                                             {"--tf-max", "-inf"},
                                             {"--stereo", "--ipd", "nan"}}) {
    std::vector<std::string> args = {"render", "--demo", "scroll", "--size", "16x8", "-o",
                                     (dir / "o.png").string()};
    args.insert(args.end(), o.begin(), o.end());
    const std::string& flag = o[o.size() - 2];
    expectRefused(args, flag, "must be a finite number");
    EXPECT_FALSE(fs::exists(dir / "o.png"));
  }
  expectRefused({"xr", "--demo", "scroll", "--step", "nan"}, "--step", "must be a finite number");
}

// A constant volume has no window of its own: the default is one unit
// above its value (was "--tf-max: must be greater than --tf-min", exit 2,
// for a user who gave no TF at all).
TEST_F(Hardening, ConstantVolumeHasAValidDefaultWindow) {
  const RunResult r = run({"render", "--volume", (dir / "v.nrrd").string(), "--curved",
                           (dir / "c.obj").string(), "--flat", (dir / "f.obj").string(), "--size",
                           "8x8", "-o", (dir / "o.png").string()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "o.png"));
}

TEST_F(Hardening, EditsAndSessionFieldsStayInRange) {
  const fs::path s = dir / "s";
  const std::string stroke =
      R"({"tool": "front", "sign": 1, "strength": 2.0, "angle_deg": 2.5, "origin": [60, 60, 40],
          "direction": [0, 0, -1], "duration_s": 0.5})";
  ASSERT_EQ(run({"apply", "--demo", "scroll", "--strokes", write("ok.json", "[" + stroke + "]").string(),
                 "--out", s.string()})
                .code,
            0);
  const std::string before = slurp(s / "ray_lengths.csv") + slurp(s / "curved.ply");
  // Strength x duration beyond a double (was an internal error), a vertex
  // stroke of 1e308 mm/s (was written as inf: the session never loaded again).
  auto applyRefused = [&](const std::string& name, const std::string& strokes,
                          const std::string& phrase) {
    expectRefused({"apply", "--session", s.string(), "--strokes", write(name, strokes).string(),
                   "--out", s.string()},
                  name, phrase);
  };
  applyRefused("inf.json", R"([{"tool": "front", "sign": 1, "strength": 1e308, "angle_deg": 2.5,
                 "origin": [60, 60, 40], "direction": [0, 0, -1], "duration_s": 1e308}])",
               "strength: must be at most 10000 mm/s");
  applyRefused("long.json", R"([{"tool": "vertex", "sign": 1, "strength": 5, "radius": 3,
                 "origin": [60, 60, 40], "direction": [0, 0, -1], "duration_s": 1e300}])",
               "duration_s: must lie in 0 .. 3600");
  EXPECT_EQ(slurp(s / "ray_lengths.csv") + slurp(s / "curved.ply"), before);
  EXPECT_EQ(run({"apply", "--session", s.string(), "--strokes", (dir / "ok.json").string(),
                 "--out", (dir / "t").string()})
                .code,
            0);

  // session.json fields out of range (session.json itself carries no hash).
  const nlohmann::json good = nlohmann::json::parse(slurp(s / "session.json"));
  auto withField = [&](const char* section, const char* key, const nlohmann::json& v) {
    nlohmann::json j = good;
    j[section][key] = v;
    std::ofstream(s / "session.json") << j.dump(2);
    return run({"apply", "--session", s.string(), "--strokes", (dir / "ok.json").string(),
                "--out", (dir / "u").string()});
  };
  expectOneErrorLine(withField("render", "opacity_scale", -1e308), "session.json",
                     "render.opacity_scale: must lie in 0 .. 1000");
  expectOneErrorLine(withField("render", "tf_max", 1e300), "session.json", "render.tf_max");
  expectOneErrorLine(withField("tool", "angle_deg", 9e18), "session.json", "tool.angle_deg");
  expectOneErrorLine(withField("tool", "strength", 1e308), "session.json", "tool.strength");
  expectOneErrorLine(withField("view", "front", 1e300), "session.json", "view.front");
  std::ofstream(s / "session.json") << good.dump(2);

  // A garbled curved.ply whose hash was fixed up: the PLY guard, not OpenMesh.
  std::string ply = slurp(s / "curved.ply");
  ply.replace(ply.find("element vertex"), 14, "elemant vertex");
  std::ofstream(s / "curved.ply", std::ios::binary) << ply;
  nlohmann::json j = good;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(ply)));
  j["files"]["curved.ply"]["fnv1a64"] = hex;
  std::ofstream(s / "session.json") << j.dump(2);
  expectRefused({"apply", "--session", s.string(), "--strokes", (dir / "ok.json").string(), "--out",
                 (dir / "w").string()},
                "curved.ply", "unknown keyword 'elemant'");
  EXPECT_FALSE(fs::exists(dir / "w"));
}

}  // namespace

}  // namespace thinvol::test
