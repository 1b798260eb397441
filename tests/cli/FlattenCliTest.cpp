// flatten, export, --curved without --flat, overlays and the crossing count,
// run as a user runs them.
#include <gtest/gtest.h>

#include "CliTestUtil.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scene/Image.hpp"
#include "scene/Mesh.hpp"
#include "scene/VolumeIO.hpp"

namespace fs = std::filesystem;

namespace {

using thinvol::test::RunResult;

class FlattenCli : public thinvol::test::CliFixture {
 protected:
  fs::path demo(const std::string& name) {
    fs::path d = dir / name;
    EXPECT_EQ(run({"demo", name, "--out", d.string()}).code, 0);
    return d;
  }
};

// One error line with the phrase (where it points is checked by the phrase).
void expectOneErrorLine(const RunResult& r, const std::string& phrase) {
  thinvol::test::expectOneErrorLine(r, "", phrase);
}

TEST_F(FlattenCli, FlattenWritesAValidFlatMesh) {
  fs::path d = demo("scroll");
  for (const char* method : {"arap", "lscm"}) {
    fs::path flat = dir / (std::string(method) + ".obj");
    RunResult r = run({"flatten", "--curved", (d / "curved.obj").string(), "-o", flat.string(),
                       "--method", method});
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* s :
         {"edge length RMS error", "area ratio", "angle distortion", "flipped faces"})
      EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
    EXPECT_NE(r.out.find("flipped faces          0"), std::string::npos) << r.out;
    // Same vertices and faces, z = 0, box at the origin, accepted as M_flat.
    auto curved = thinvol::readMesh(d / "curved.obj");
    auto m = thinvol::readMesh(flat);
    ASSERT_TRUE(m.ok() && curved.ok());
    EXPECT_EQ(m->positions.size(), curved->positions.size());
    EXPECT_EQ(m->faces, curved->faces);
    double xmin = 1e300, ymin = 1e300;
    for (const auto& p : m->positions) {
      EXPECT_EQ(p.z, 0.0);
      xmin = std::min(xmin, p.x);
      ymin = std::min(ymin, p.y);
    }
    EXPECT_EQ(xmin, 0.0);
    EXPECT_EQ(ymin, 0.0);
    RunResult c = run({"check", "--volume", (d / "volume.nrrd").string(), "--curved",
                       (d / "curved.obj").string(), "--flat", flat.string()});
    EXPECT_EQ(c.code, 0) << c.err;
    EXPECT_EQ(c.err.find("warning"), std::string::npos) << c.err;  // already CCW, in xy
  }
}

TEST_F(FlattenCli, BadInputIsOneLine) {
  fs::path tet = dir / "tet.obj";
  std::ofstream(tet) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n";
  fs::path out = dir / "out.obj";
  expectOneErrorLine(run({"flatten", "--curved", tet.string(), "-o", out.string()}), "closed");
  EXPECT_FALSE(fs::exists(out));
  expectOneErrorLine(run({"flatten", "--curved", (dir / "none.obj").string(), "-o", out.string()}),
                     "none.obj");
  RunResult m = run({"flatten", "--curved", tet.string(), "-o", out.string(), "--method", "abf"});
  EXPECT_EQ(m.code, 2);
  // export needs --layers for tiff.
  expectOneErrorLine(run({"export", "--demo", "scroll", "--out", (dir / "e").string()}),
                     "--layers");
  // render with a non-disc M_curv alone fails the same way.
  fs::path d = demo("dome");
  expectOneErrorLine(run({"render", "--volume", (d / "volume.nrrd").string(), "--curved",
                          tet.string(), "-o", (dir / "x.png").string()}),
                     "closed");
}

TEST_F(FlattenCli, RenderWithCurvedOnly) {
  fs::path d = demo("scroll");
  fs::path png = dir / "r.png", saved = dir / "saved.obj";
  RunResult r = run({"render", "--volume", (d / "volume.nrrd").string(), "--curved",
                     (d / "curved.obj").string(), "--fit", "--size", "200", "-o", png.string(),
                     "--save-flat", saved.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("flattened M_curv with ARAP"), std::string::npos) << r.err;
  auto img = thinvol::readPngRGBA(png);
  ASSERT_TRUE(img.ok());
  // The scroll's unrolling lies horizontal, like its own M_flat (640 x 75 mm).
  EXPECT_EQ(img->width, 200);
  EXPECT_LT(img->height, 40);
  // The saved M_flat renders the same image when given back.
  fs::path png2 = dir / "r2.png";
  RunResult r2 = run({"render", "--volume", (d / "volume.nrrd").string(), "--curved",
                      (d / "curved.obj").string(), "--flat", saved.string(), "--fit", "--size",
                      "200", "-o", png2.string()});
  ASSERT_EQ(r2.code, 0) << r2.err;
  auto img2 = thinvol::readPngRGBA(png2);
  ASSERT_TRUE(img2.ok());
  EXPECT_LT(thinvol::compareImages(*img, *img2).rmse, 1.0);
}

TEST_F(FlattenCli, OverlaysAndCrossingCount) {
  fs::path a = dir / "a.png", b = dir / "b.png", c = dir / "c.png";
  ASSERT_EQ(run({"render", "--demo", "dome", "--fit", "--size", "64", "-o", a.string()}).code, 0);
  RunResult rd = run({"render", "--demo", "dome", "--fit", "--size", "64", "--overlay",
                      "distortion", "-o", b.string()});
  ASSERT_EQ(rd.code, 0) << rd.err;
  EXPECT_NE(thinvol::test::slurp(a),
            thinvol::test::slurp(b));  // the dome's M_flat is not isometric
  // Thick segments on the scroll (radius 16..52 mm) cross on the inner winding.
  RunResult cc = run({"check", "--demo", "scroll", "--front", "25", "--back", "25"});
  ASSERT_EQ(cc.code, 0) << cc.err;
  auto pos = cc.out.find("ray crossing: ");
  ASSERT_NE(pos, std::string::npos) << cc.out;
  long crossed = std::stol(cc.out.substr(pos + 14));
  EXPECT_GT(crossed, 0);
  RunResult thin = run({"check", "--demo", "scroll"});
  EXPECT_NE(thin.out.find("ray crossing: 0 vertices"), std::string::npos) << thin.out;
  RunResult rc =
      run({"render", "--demo", "scroll", "--fit", "--size", "128", "--front", "25", "--back", "25",
           "--overlay", "crossing", "--clamp-crossing", "-o", c.string()});
  ASSERT_EQ(rc.code, 0) << rc.err;
  EXPECT_NE(rc.err.find("limited at " + std::to_string(crossed) + " of"), std::string::npos)
      << rc.err;
  expectOneErrorLine(run({"render", "--demo", "dome", "--context", "--overlay", "crossing", "-o",
                          (dir / "x.png").string()}),
                     "--overlay");
}

TEST_F(FlattenCli, ExportLayersAndRender) {
  fs::path out = dir / "export";
  RunResult r =
      run({"export", "--demo", "scroll", "--layers", "5", "--size", "96", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"layers/00.tif", "layers/01.tif", "layers/02.tif", "layers/03.tif",
                        "layers/04.tif", "render.png", "mask.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "layers" / "05.tif"));
  auto layers = thinvol::loadVolume(out / "layers");
  ASSERT_TRUE(layers.ok()) << layers.error().message();
  EXPECT_EQ(layers->type(), thinvol::VoxelType::U16);
  auto render = thinvol::readPngRGBA(out / "render.png");
  ASSERT_TRUE(render.ok());
  EXPECT_EQ(layers->dims(), glm::ivec3(96, render->height, 5));
  // The ink on the front face is in the front layers, not the back ones.
  auto [lo, hi] = layers->valueRange();
  EXPECT_GT(hi, 200.0);
}

TEST_F(FlattenCli, ObjExportRoundTripsThroughFlatFromUV) {
  fs::path d = demo("dome");
  fs::path flat = dir / "flat.obj", out = dir / "obj";
  ASSERT_EQ(run({"flatten", "--curved", (d / "curved.obj").string(), "-o", flat.string()}).code, 0);
  // No volume needed for the OBJ.
  RunResult r = run({"export", "--curved", (d / "curved.obj").string(), "--flat", flat.string(),
                     "--format", "obj", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  auto raw = thinvol::readMesh(out / "mesh.obj", true);
  ASSERT_TRUE(raw.ok()) << raw.error().message();
  double umax = 0.0, vmax = 0.0;
  for (const auto& t : raw->uv) {
    EXPECT_GE(t.x, 0.0);
    EXPECT_GE(t.y, 0.0);
    umax = std::max(umax, t.x);
    vmax = std::max(vmax, t.y);
  }
  EXPECT_NEAR(std::max(umax, vmax), 1.0, 1e-6);  // the larger side spans [0, 1]
  thinvol::MeshPairLoadOptions mo;
  mo.flatFromUV = true;
  std::vector<std::string> warnings;
  auto pair = thinvol::loadMeshPair(out / "mesh.obj", mo, &warnings);
  ASSERT_TRUE(pair.ok()) << pair.error().message();
  auto given = thinvol::readMesh(flat);
  ASSERT_TRUE(given.ok());
  // flatten scales M_flat to M_curv's area, --flat-from-uv scales UVs to it:
  // the same mesh up to translation (float precision of the files).
  double worst = 0.0, size = 0.0;
  for (std::size_t v = 0; v < given->positions.size(); ++v) {
    glm::dvec3 a = pair->flat[v] - pair->flat[0], b = given->positions[v] - given->positions[0];
    worst = std::max(worst, glm::length(a - b));
    size = std::max(size, glm::length(b));
  }
  EXPECT_LT(worst, 1e-5 * size);
  // And the demo's export with --flat-from-uv renders.
  RunResult rr = run({"render", "--volume", (d / "volume.nrrd").string(), "--curved",
                      (out / "mesh.obj").string(), "--flat-from-uv", "--fit", "--size", "48", "-o",
                      (dir / "uv.png").string()});
  EXPECT_EQ(rr.code, 0) << rr.err;
}

}  // namespace
