// Wrong geometry is never silent: M_curv wholly outside the volume is one
// error line (exit 2, no image) naming the flag that would place it; mostly
// outside is a warning and a render; `--mesh-space ras` reads RAS meshes
// (x and y negated), equal to the LPS mesh's render. The scene: the demo
// scroll's volume at 0.25 mm with its origin at (5, 5, 5) mm, so that a
// mirrored mesh and a mesh in voxel indices both land outside it.
#include <gtest/gtest.h>

#include "CliTestUtil.hpp"
#include "scene/Mesh.hpp"
#include "scene/Phantoms.hpp"
#include "scene/VolumeIO.hpp"

namespace fs = std::filesystem;

namespace {

class MeshPlacementCli : public thinvol::test::CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    auto ph = thinvol::makePhantom("scroll");
    ASSERT_TRUE(ph.ok());
    thinvol::Volume v = ph->volume;
    const thinvol::Volume original = v;
    v.setSpacing(glm::dvec3(0.25));
    v.setOrigin(glm::dvec3(5.0));
    ASSERT_TRUE(thinvol::saveVolume(v, dir / "volume.nrrd").ok());
    // The same vertices relative to the voxels.
    for (const glm::dvec3& p : ph->mesh.curved) {
      const glm::dvec3 index = original.physicalToIndex(p);
      lps_.push_back(v.indexToPhysical(index));
      voxel_.push_back(index);
      ras_.push_back(glm::dvec3(-lps_.back().x, -lps_.back().y, lps_.back().z));
      // Two thirds of the box further along x: most of it outside.
      const double shift = 0.66 * 127.0 * 0.25;
      shifted_.push_back(lps_.back() + glm::dvec3(shift, 0.0, 0.0));
    }
    faces_ = ph->mesh.faces;
    ASSERT_TRUE(thinvol::writeMesh(dir / "flat.obj", ph->mesh.flat, faces_).ok());
    for (auto [name, pts] : {std::pair{"lps.obj", &lps_}, std::pair{"ras.obj", &ras_},
                             std::pair{"voxel.obj", &voxel_}, std::pair{"shifted.obj", &shifted_}})
      ASSERT_TRUE(thinvol::writeMesh(dir / name, *pts, faces_).ok());
  }
  thinvol::test::RunResult render(const std::string& curved, const std::string& out,
                                  std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"render",   "--cpu",  "--volume", (dir / "volume.nrrd").string(),
                                     "--curved", (dir / curved).string(),
                                     "--flat",   (dir / "flat.obj").string(),
                                     "--fit",    "--size", "64",
                                     "--front",  "1",      "--back",   "1",
                                     "-o",       (dir / out).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return run(args);
  }
  std::vector<glm::dvec3> lps_, ras_, voxel_, shifted_;
  std::vector<thinvol::Face> faces_;
};

TEST_F(MeshPlacementCli, WhollyOutsideIsOneLineNamingTheFix) {
  auto r = render("ras.obj", "ras.png");
  thinvol::test::expectOneErrorLine(r, (dir / "ras.obj").string(),
                                    "lies entirely outside the volume");
  EXPECT_NE(r.err.find("with --mesh-space ras 100% would be"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "ras.png"));
  auto v = render("voxel.obj", "voxel.png");
  EXPECT_NE(v.err.find("--mesh-units voxel"), std::string::npos) << v.err;
  EXPECT_FALSE(v.code == 0 && v.err.find("warning") == std::string::npos) << v.err;
}

TEST_F(MeshPlacementCli, TheNamedFlagRendersAsTheCorrectMesh) {
  auto a = render("lps.obj", "lps.png");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.err.find("warning"), std::string::npos) << a.err;
  auto b = render("ras.obj", "ras.png", {"--mesh-space", "ras"});
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(thinvol::test::slurp(dir / "lps.png"), thinvol::test::slurp(dir / "ras.png"));
  auto c = render("voxel.obj", "voxel.png", {"--mesh-units", "voxel"});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(c.err.find("warning"), std::string::npos) << c.err;
  auto d = render("voxel.obj", "bad.png", {"--mesh-units", "voxel", "--mesh-space", "ras"});
  thinvol::test::expectOneErrorLine(d, "--mesh-space", "applies to physical coordinates");
}

TEST_F(MeshPlacementCli, MostlyOutsideWarnsAndRenders) {
  auto r = render("shifted.obj", "shifted.png");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + (dir / "shifted.obj").string() + ": only "),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("% of M_curv's vertices lie inside the volume"), std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::exists(dir / "shifted.png"));
  // check reports the overlap itself (and still fails only when none is inside).
  auto c = run({"check", "--volume", (dir / "volume.nrrd").string(), "--curved",
                (dir / "shifted.obj").string(), "--flat", (dir / "flat.obj").string()});
  EXPECT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("inside "), std::string::npos) << c.out;
}

}  // namespace
