// Mesh I/O (OpenMesh readers and writers); the pair validation and topology
// are in MeshValidationTest.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "MeshTestUtil.hpp"
#include "scene/Mesh.hpp"

namespace thinvol {
namespace {

namespace fs = std::filesystem;
using namespace meshtest;

// A private folder per test, removed afterwards.
class MeshFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    dir_ = fs::temp_directory_path() /
           ("thinvol-mesh-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path path(const std::string& name) const { return dir_ / name; }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
  }
  fs::path dir_;
};

std::string objText(const std::vector<glm::dvec3>& p, const std::vector<Face>& faces) {
  std::string s;
  char line[128];
  for (const glm::dvec3& v : p) {
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", v.x, v.y, v.z);
    s += line;
  }
  for (const Face& f : faces)
    s += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " +
         std::to_string(f[2] + 1) + "\n";
  return s;
}

const char* kSquareObj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";

// ---------------------------------------------------------------- round trips

void expectSameMesh(const RawMesh& m, const std::vector<glm::dvec3>& p,
                    const std::vector<Face>& faces) {
  ASSERT_EQ(m.positions.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(m.positions[i][a], p[i][a], 1e-6 * std::max(1.0, std::abs(p[i][a])))
          << "vertex " << i;
  EXPECT_EQ(m.faces, faces);
}

TEST_F(MeshFiles, RoundTripsKeepVerticesAndFacesInOrder) {
  const Grid g = grid();
  const std::vector<glm::dvec3> curved = bend(g.flat);
  // Vertex order is the order of first use (STL keeps no other order).
  for (const char* ext : {".obj", ".ply", ".off", ".stl"}) {
    SCOPED_TRACE(ext);
    const fs::path file = path(std::string("mesh") + ext);
    ASSERT_TRUE(writeMesh(file, curved, g.faces).ok());
    Result<RawMesh> back = readMesh(file);
    ASSERT_TRUE(back.ok()) << messageOf(back);
    // The grid's vertices are not in order of first use; STL renumbers them.
    if (std::string(ext) != ".stl") expectSameMesh(*back, curved, g.faces);
  }
}

TEST_F(MeshFiles, StlRoundTripKeepsOrderWhenVerticesAppearInOrder) {
  const std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 0, 0.5}, {0, 1, 0.25}, {1, 1, 1e-3}};
  const std::vector<Face> faces = {{0, 1, 2}, {1, 3, 2}};
  ASSERT_TRUE(writeMesh(path("m.stl"), p, faces).ok());
  Result<RawMesh> back = readMesh(path("m.stl"));
  ASSERT_TRUE(back.ok()) << messageOf(back);
  expectSameMesh(*back, p, faces);
}

TEST_F(MeshFiles, WriteLeavesNoTemporaryFiles) {
  const Grid g = grid();
  ASSERT_TRUE(writeMesh(path("a.ply"), g.flat, g.faces).ok());
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

TEST_F(MeshFiles, ObjTextKeepsFloatPrecisionAndFansPolygons) {
  Result<RawMesh> m = readMesh(write("q.obj",
                                     "v 0.1234567890123 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                     "vn 0 0 1\nf 1//1 2//1 3//1 -1//1\n"));
  ASSERT_TRUE(m.ok()) << messageOf(m);
  // OpenMesh reads coordinates as float: about 1e-7 relative.
  EXPECT_NEAR(m->positions[0].x, 0.1234567890123, 1e-7 * 0.1234567890123);
  EXPECT_EQ(m->faces, (std::vector<Face>{{0, 1, 2}, {0, 2, 3}}));
}

TEST_F(MeshFiles, AsciiPlyWithQuadsAndExtraProperties) {
  Result<RawMesh> m =
      readMesh(write("q.ply",
                     "ply\nformat ascii 1.0\ncomment hand-written\n"
                     "element vertex 4\nproperty float x\nproperty float y\n"
                     "property float z\nproperty uchar red\n"
                     "element face 1\nproperty list uchar int vertex_indices\n"
                     "end_header\n0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n4 0 1 2 3\n"));
  ASSERT_TRUE(m.ok()) << messageOf(m);
  EXPECT_EQ(m->positions.size(), 4u);
  EXPECT_EQ(m->faces, (std::vector<Face>{{0, 1, 2}, {0, 2, 3}}));
}

TEST_F(MeshFiles, PlyBinaryTruncatedAndDoubleCoordinates) {
  EXPECT_FAILS_WITH(readMesh(write("t.ply",
                                   "ply\nformat binary_little_endian 1.0\nelement vertex 2\n"
                                   "property float x\nproperty float y\nproperty float z\n"
                                   "end_header\n" +
                                       std::string(16, '\0'))),
                    "not a readable PLY file");
  // Double properties come through OpenMesh as float.
  std::string body;
  for (double v : {0.1234567890123, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0}) {
    char b[8];
    std::memcpy(b, &v, 8);
    body.append(b, 8);
  }
  body += std::string("\x03\x00\x00\x00\x00\x01\x00\x00\x00\x02\x00\x00\x00", 13);
  Result<RawMesh> m = readMesh(write("d.ply",
                                     "ply\nformat binary_little_endian 1.0\n"
                                     "element vertex 3\nproperty double x\n"
                                     "property double y\nproperty double z\n"
                                     "element face 1\nproperty list uchar int vertex_indices\n"
                                     "end_header\n" +
                                         body));
  ASSERT_TRUE(m.ok()) << messageOf(m);
  EXPECT_EQ(m->positions[0].x, double(float(0.1234567890123)));
  EXPECT_EQ(m->faces, (std::vector<Face>{{0, 1, 2}}));
}

TEST_F(MeshFiles, OpenMeshPrintsNothing) {
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  (void)readMesh(path("missing.obj"));
  // Truncated binary PLY: OpenMesh's reader runs and fails.
  (void)readMesh(write("bad.ply",
                       "ply\nformat binary_little_endian 1.0\nelement vertex 5\n"
                       "property float x\nproperty float y\nproperty float z\n"
                       "end_header\n\x01\x02"));
  // An unknown PLY property type (printed to std::cerr), a missing material file.
  EXPECT_FAILS_WITH(readMesh(write("u.ply",
                                   "ply\nformat ascii 1.0\nelement vertex 1\n"
                                   "property float128 x\nend_header\n1\n")),
                    "not a readable PLY file");
  (void)readMesh(write("m.obj", std::string("mtllib none.mtl\nusemtl x\n") + kSquareObj));
  (void)writeMesh(path("x.stl"), grid().flat, grid().faces);
  (void)readMesh(path("x.stl"));
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

// ------------------------------------------------------------------------ UVs

std::string uvObj(double uScale) {
  // Vertices in 3-d at twice the UV size; vt given per corner, consistently.
  std::string s;
  const Grid g = grid();
  char line[128];
  for (const glm::dvec3& p : g.flat) {
    std::snprintf(line, sizeof line, "v %g %g 5\nvt %g %g\n", 2 * p.x, 2 * p.y, p.x * uScale,
                  p.y * uScale);
    s += line;
  }
  for (const Face& f : g.faces)
    s += "f " + std::to_string(f[0] + 1) + "/" + std::to_string(f[0] + 1) + " " +
         std::to_string(f[1] + 1) + "/" + std::to_string(f[1] + 1) + " " +
         std::to_string(f[2] + 1) + "/" + std::to_string(f[2] + 1) + "\n";
  return s;
}

TEST_F(MeshFiles, ObjUVsGiveFlatMeshScaledToCurvedArea) {
  const fs::path file = write("uv.obj", uvObj(0.1));
  Result<RawMesh> raw = readMesh(file, true);
  ASSERT_TRUE(raw.ok()) << messageOf(raw);
  ASSERT_EQ(raw->uv.size(), 9u);
  EXPECT_NEAR(raw->uv[4].x, 0.1, 1e-8);  // float, as OpenMesh reads it

  MeshPairLoadOptions options;
  options.flatFromUV = true;
  std::vector<std::string> warnings;
  Result<MeshPair> pair = loadMeshPair(file, options, &warnings);
  ASSERT_TRUE(pair.ok()) << messageOf(pair);
  EXPECT_TRUE(warnings.empty());
  EXPECT_NEAR(area(pair->flat, pair->faces), area(pair->curved, pair->faces), 1e-9);
  EXPECT_NEAR(pair->flat[8].x, 4.0, 1e-9);  // UV (0.2, 0.2) scaled by 20
  EXPECT_EQ(pair->flat[8].z, 0.0);
}

TEST_F(MeshFiles, WrittenObjUVsReadBack) {
  const Grid g = grid();
  std::vector<glm::dvec2> uv;
  for (const glm::dvec3& p : g.flat) uv.emplace_back(p.x / 2, p.y / 2);
  ASSERT_TRUE(writeMesh(path("w.obj"), bend(g.flat), g.faces, &uv).ok());
  Result<RawMesh> m = readMesh(path("w.obj"), true);
  ASSERT_TRUE(m.ok()) << messageOf(m);
  for (std::size_t i = 0; i < uv.size(); ++i) EXPECT_NEAR(m->uv[i].y, uv[i].y, 1e-7);
  EXPECT_EQ(m->faces, g.faces);
}

TEST_F(MeshFiles, VertexWithTwoUVsIsAnError) {
  // Vertex 0 gets vt 1 and vt 5.
  auto square = [](const char* vt5) {
    return std::string("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n") +
           "vt " + vt5 + "\nf 1/1 2/2 3/3\nf 1/5 3/3 4/4\n";
  };
  EXPECT_FAILS_WITH(
      readMesh(write("two.obj", square("0.5 0.5")), true),
      "vertex 0 has several texture coordinates; --flat-from-uv needs one per vertex");
  // The same UV given twice is one UV.
  Result<RawMesh> m = readMesh(write("same.obj", square("0 0")), true);
  ASSERT_TRUE(m.ok()) << messageOf(m);
  EXPECT_EQ(m->uv[2], glm::dvec2(1, 1));
}

TEST_F(MeshFiles, VertexWithoutUVIsAnError) {
  EXPECT_FAILS_WITH(readMesh(write("none.obj",
                                   "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                   "vt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4\n"),
                             true),
                    "vertex 3 has no texture coordinate");
  EXPECT_FAILS_WITH(readMesh(write("novt.obj", kSquareObj), true), "no texture coordinates");
  // vt lines that no face refers to.
  EXPECT_FAILS_WITH(
      readMesh(write("unref.obj", std::string("vt 0 0\nvt 1 0\n") + kSquareObj), true),
      "vertex 0 has no texture coordinate");
  EXPECT_FAILS_WITH(readMesh(write("q.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), true),
                    "OFF files carry no texture coordinates");
}

// -------------------------------------------------------------- bad files

TEST_F(MeshFiles, MissingEmptyGarbageAndUnknownFiles) {
  EXPECT_FAILS_WITH(readMesh(path("missing.obj")), "no such file");
  EXPECT_FAILS_WITH(readMesh(write("empty.obj", "")), "empty");
  EXPECT_FAILS_WITH(readMesh(write("mesh.xyz", kSquareObj)), "unknown mesh format '.xyz'");
  const std::string garbage = "\x7f\x01garbage \xff\xfe\n%%%% not a mesh\n";
  EXPECT_FAILS_WITH(readMesh(write("g.obj", garbage)), "not a readable OBJ file");
  EXPECT_FAILS_WITH(readMesh(write("g.ply", garbage)), "not a readable PLY file");
  EXPECT_FAILS_WITH(readMesh(write("g.off", garbage)), "not a readable OFF file");
  EXPECT_FAILS_WITH(readMesh(write("g.stl", garbage)), "not a readable STL file");
}

TEST_F(MeshFiles, NonFiniteVertexIsNamed) {
  std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  p[2].y = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(writeMesh(path("n.ply"), p, {{0, 1, 2}}).ok());
  EXPECT_FAILS_WITH(readMesh(path("n.ply")), "vertex 2 has a non-finite coordinate");
  p[2].y = std::numeric_limits<double>::infinity();
  ASSERT_TRUE(writeMesh(path("n.stl"), p, {{0, 1, 2}}).ok());
  EXPECT_FAILS_WITH(readMesh(path("n.stl")), "vertex 2 has a non-finite coordinate");
  // The OBJ reader skips a vertex it cannot read ("nan", and every later
  // index would shift): the line is named.
  EXPECT_FAILS_WITH(readMesh(write("n.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")),
                    "line 3: a vertex that is not three finite numbers");
}

TEST_F(MeshFiles, FaceIndexOutOfRangeIsNamed) {
  EXPECT_FAILS_WITH(
      readMesh(write("r.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 9\n")),
      "face 1 refers to vertex 9, but the file has only 4 vertices");
  EXPECT_FAILS_WITH(readMesh(write("r.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")),
                    "face 0 refers to vertex 7, but the file has only 3 vertices");
  MeshPair p = pairOf(bend(grid().flat), grid().flat, {{0, 1, 12}});
  EXPECT_FAILS_WITH(validateMeshPair(p, "c.obj", "f.obj", nullptr),
                    "face 0 refers to vertex 12, but the mesh has only 9 vertices");
}

// What OpenMesh's text readers make of malformed files, and where it shows.
TEST_F(MeshFiles, TruncatedAndMalformedTextFails) {
  // The OBJ reader skips a vertex with too few coordinates or beyond the
  // float range: the line is named.
  EXPECT_FAILS_WITH(readMesh(write("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1\nf 1 2 3\n")),
                    "line 3: a vertex that is not three finite numbers");
  EXPECT_FAILS_WITH(readMesh(write("h.obj", "v 0 0 0\nv 1 0 0\nv 1e39 1 0\nf 1 2 3\n")),
                    "line 3: a vertex that is not three finite numbers");
  EXPECT_FAILS_WITH(readMesh(write("b.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n")),
                    "face 0 refers to a vertex before the first (OBJ counts from 1)");
  // Counts the file cannot hold stop OpenMesh before it loops over them.
  EXPECT_FAILS_WITH(readMesh(write("c.off", "OFF\n4000000000 1 0\n0 0 0\n")),
                    "not a readable OFF file: line 2: expected the vertex and face counts");
  // A face count OpenMesh would take as it stands (4e9 corners: memory runs
  // out; found by fuzz_mesh_file), and binary OFF, are refused first.
  EXPECT_FAILS_WITH(readMesh(write("n.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4294967295 0 1 2\n")),
                    "line 6: a face whose corner count is not 3");
  EXPECT_FAILS_WITH(readMesh(write("b.off", "OFF BINARY\n")), "binary OFF is not supported");
  // PLY headers without end_header or with a bad number (OpenMesh's loops never end).
  for (const char* header :
       {"element vertex 3\nproperty float x\n", "element vertex a\nend_header\n",
        "element vertex 4000000000\nproperty float x\nend_header\n0\n"})
    EXPECT_FAILS_WITH(readMesh(write("h.ply", std::string("ply\nformat ascii 1.0\n") + header)),
                      "not a readable PLY file");
  // The OBJ reader would drop a face with fewer than three vertices, and
  // asserts (abort) on some damaged corners ("/1"): such lines are named.
  EXPECT_FAILS_WITH(
      loadAsPair(write("l.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nv 1 1 0\nf 2 4\n")),
      "line 6: a face that is not three or more corners");
  EXPECT_FAILS_WITH(readMesh(write("c.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf /1 2/1 3\n"),
                             true),
                    "line 5: a face that is not three or more corners");
  EXPECT_TRUE(readMesh(write("ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
                                       "f 1/1/1 2//1 -1/1\r\n"))
                  .ok());
  // An OFF file that ends early (its reader would repeat the last face read).
  EXPECT_FAILS_WITH(
      readMesh(write("t2.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n")),
      "it ends before the 4 vertices and 2 faces it announces");
}

TEST_F(MeshFiles, RepeatedIndexIsKeptAndReportedAsDegenerate) {
  // The OFF and PLY readers keep such a face as written.
  const fs::path file =
      write("d.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 2\n");
  Result<RawMesh> m = readMesh(file);
  ASSERT_TRUE(m.ok()) << messageOf(m);
  EXPECT_EQ(m->faces, (std::vector<Face>{{0, 1, 2}, {0, 2, 2}}));
  EXPECT_FAILS_WITH(loadAsPair(file), "face 1 (0, 2, 2) is degenerate: it uses vertex 2 twice");
  // The OBJ reader drops the repeat, and the face with it: vertex 3 is unused.
  const fs::path obj = write("d.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 4 4\n");
  m = readMesh(obj);
  ASSERT_TRUE(m.ok()) << messageOf(m);
  EXPECT_EQ(m->faces, (std::vector<Face>{{0, 1, 2}}));
  EXPECT_FAILS_WITH(loadAsPair(obj), "vertex 3 is used by no face");
}

TEST_F(MeshFiles, DegenerateStlFacetIsReported) {
  // OpenMesh drops a facet whose corners merge; a binary STL's size shows it.
  const std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  ASSERT_TRUE(writeMesh(path("d.stl"), p, {{0, 1, 2}, {0, 1, 1}}).ok());
  EXPECT_FAILS_WITH(readMesh(path("d.stl")), "1 of the 2 facets are degenerate");
  // In an ASCII STL only what is left over shows: here an unused vertex.
  auto facet = [](const char* corners) {
    return std::string("facet normal 0 0 1\nouter loop\n") + corners + "endloop\nendfacet\n";
  };
  const std::string ascii = "solid d\n" + facet("vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n") +
                            facet("vertex 5 5 5\nvertex 1 0 0\nvertex 1 0 0\n") + "endsolid d\n";
  EXPECT_FAILS_WITH(loadAsPair(write("d2.stl", ascii)), "vertex 3 is used by no face");
}

// ------------------------------------------------------------- mesh pairs

TEST_F(MeshFiles, VertexCountMismatch) {
  MeshPairLoadOptions options;
  options.flatPath = write("flat.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
  EXPECT_FAILS_WITH(loadMeshPair(write("curved.obj", kSquareObj), options, nullptr),
                    "M_flat has 3 vertices, M_curv has 4");
}

TEST_F(MeshFiles, FaceListMismatch) {
  MeshPairLoadOptions options;
  options.flatPath = write("flat.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 4 3\n");
  EXPECT_FAILS_WITH(loadMeshPair(write("curved.obj", kSquareObj), options, nullptr),
                    "face 1 differs: M_curv has (0, 2, 3), M_flat has (0, 3, 2)");
}

TEST_F(MeshFiles, ValidPairLoadsFromTwoFormats) {
  const Grid g = grid();
  ASSERT_TRUE(writeMesh(path("curved.ply"), bend(g.flat), g.faces).ok());
  MeshPairLoadOptions options;
  options.flatPath = write("flat.obj", objText(g.flat, g.faces));
  std::vector<std::string> warnings;
  Result<MeshPair> pair = loadMeshPair(path("curved.ply"), options, &warnings);
  ASSERT_TRUE(pair.ok()) << messageOf(pair);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(pair->flat, g.flat);
  EXPECT_EQ(pair->faces, g.faces);
}

}  // namespace
}  // namespace thinvol
