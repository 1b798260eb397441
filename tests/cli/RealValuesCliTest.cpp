// Real scans through the command line: the Colin27 MRI of Debian's
// mricron-data with a mesh written in RAS (check says so and names
// --mesh-space ras; render refuses it, with the flag it renders), a uint16
// scan whose air and outliers must not set the transfer function (the
// default window comes from the values the shell samples; check prints it,
// render uses it), and a float volume with NaN/Inf voxels (check counts them).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <regex>

#include "CliTestUtil.hpp"
#include "TestPhantoms.hpp"
#include "scene/Image.hpp"
#include "scene/Mesh.hpp"
#include "scene/Phantoms.hpp"
#include "scene/VolumeIO.hpp"

namespace fs = std::filesystem;

namespace {

using thinvol::test::RunResult;

// Colin27 (1 mm, skull stripped to the head), installed by scripts/setup.sh.
const char* const kColin = "/usr/share/mricron/templates/ch2better.nii.gz";

// A 12 x 12 mm sheet of 13 x 13 vertices, slightly curved, centred on c.
thinvol::MeshPair sheet(const glm::dvec3& c) {
  thinvol::MeshPair m;
  const int n = 12;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double u = 12.0 * i / n - 6.0, v = 12.0 * j / n - 6.0;
      m.flat.emplace_back(u + 6.0, v + 6.0, 0.0);
      m.curved.push_back(c + glm::dvec3(u, v, -(u * u + v * v) / 60.0));
    }
  auto id = [&](int i, int j) { return std::uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

bool inside(const thinvol::Volume& v, const glm::dvec3& p) {
  const glm::dvec3 i = v.physicalToIndex(p);
  return glm::all(glm::greaterThanEqual(i, glm::dvec3(-0.5))) &&
         glm::all(glm::lessThanEqual(i, glm::dvec3(v.dims()) - 0.5));
}

class RealValuesCli : public thinvol::test::CliFixture {
 protected:
  std::vector<std::string> data(const fs::path& volume, const std::string& curved) {
    return {"--volume", volume.string(), "--curved", (dir / curved).string(),
            "--flat",   (dir / "flat.obj").string()};
  }
  std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  }
};

TEST_F(RealValuesCli, Colin27WithARasMeshNamesTheFlag) {
  ASSERT_TRUE(fs::exists(kColin)) << kColin << ": scripts/setup.sh installs mricron-data";
  auto volume = thinvol::loadVolume(kColin);
  ASSERT_TRUE(volume.ok()) << volume.error().message();
  // A place in the head (the brightest of the candidates) whose mirror
  // image (x and y negated: RAS read as LPS) lies wholly outside the
  // volume's box: Colin27's box is symmetric in x, not in y.
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi = -lo;
  const glm::ivec3 d = volume->dims() - 1;
  for (int k = 0; k < 8; ++k) {
    const glm::dvec3 p =
        volume->indexToPhysical(glm::dvec3(k & 1 ? d.x : 0, k & 2 ? d.y : 0, k & 4 ? d.z : 0));
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  std::optional<thinvol::MeshPair> found;
  double best = 0.0;
  for (int iy = 0; iy <= 40; ++iy)
    for (int iz = 2; iz <= 8; ++iz)
      for (double fx : {0.3, 0.5, 0.7}) {
        const glm::dvec3 c(lo.x + fx * (hi.x - lo.x), lo.y + (0.8 + 0.005 * iy) * (hi.y - lo.y),
                           lo.z + 0.1 * iz * (hi.z - lo.z));
        thinvol::MeshPair m = sheet(c);
        bool ok = true;
        double sum = 0.0;
        for (const glm::dvec3& p : m.curved) {
          ok = ok && inside(*volume, p) && !inside(*volume, glm::dvec3(-p.x, -p.y, p.z));
          if (ok) sum += volume->samplePhysical(p);
        }
        if (ok && sum > best) {
          best = sum;
          found = m;
        }
      }
  ASSERT_TRUE(found) << "no place in Colin27 whose mirror image is outside";
  std::vector<glm::dvec3> ras;
  for (const glm::dvec3& p : found->curved) ras.emplace_back(-p.x, -p.y, p.z);
  ASSERT_TRUE(thinvol::writeMesh(dir / "ras.obj", ras, found->faces).ok());
  ASSERT_TRUE(thinvol::writeMesh(dir / "flat.obj", found->flat, found->faces).ok());

  RunResult c = run(cat({"check"}, data(kColin, "ras.obj")));
  EXPECT_EQ(c.code, 2) << c.out << c.err;
  EXPECT_NE(c.out.find("vertices     0.0% inside"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("with --mesh-space ras 100.0% of the vertices would be inside"),
            std::string::npos)
      << c.out;
  thinvol::test::expectOneErrorLine(c, "ras.obj", "--mesh-space ras");

  RunResult fixed = run(cat({"check", "--mesh-space", "ras"}, data(kColin, "ras.obj")));
  EXPECT_EQ(fixed.code, 0) << fixed.err;
  EXPECT_NE(fixed.out.find("vertices     100.0% inside"), std::string::npos) << fixed.out;

  const std::string png = (dir / "colin.png").string();
  RunResult r = run(cat({"render", "--cpu", "--fit", "--size", "48", "-o", png},
                        data(kColin, "ras.obj")));
  thinvol::test::expectOneErrorLine(r, "ras.obj", "--mesh-space ras");
  EXPECT_FALSE(fs::exists(png));
  r = run(cat({"render", "--cpu", "--fit", "--size", "48", "--mesh-space", "ras", "--front", "3",
               "--back", "3", "-o", png},
              data(kColin, "ras.obj")));
  ASSERT_EQ(r.code, 0) << r.err;
  auto img = thinvol::readPngRGBA(png);
  ASSERT_TRUE(img.ok());
  std::size_t drawn = 0;
  for (const auto& p : img->pixels) drawn += p.a > 0.0f;
  EXPECT_GT(drawn, img->pixels.size() / 4) << "the sheet in the head draws the MRI";
}

// The default window of a 16-bit scan: the percentiles of what the shell
// samples, not a quarter of a range its air and two outliers set.
TEST_F(RealValuesCli, Uint16DefaultWindowComesFromTheShellsSamples) {
  auto ph = thinvol::makePhantom("scroll");
  ASSERT_TRUE(ph.ok());
  const glm::ivec3 far = ph->volume.dims() - 1;
  const thinvol::Volume v = thinvol::test::retypedVolume(
      ph->volume, thinvol::VoxelType::U16, [&](int x, int y, int z, double value) {
        if (x == 0 && y == 0 && z == 0) return 0.0;
        if (glm::ivec3(x, y, z) == far) return 65535.0;
        return 30000.0 + 2.0 * value;
      });
  ASSERT_TRUE(thinvol::saveVolume(v, dir / "scan.nrrd").ok());
  ASSERT_TRUE(thinvol::writeMesh(dir / "curved.obj", ph->mesh.curved, ph->mesh.faces).ok());
  ASSERT_TRUE(thinvol::writeMesh(dir / "flat.obj", ph->mesh.flat, ph->mesh.faces).ok());
  const auto in = data(dir / "scan.nrrd", "curved.obj");
  const std::vector<std::string> slab = {"--front", "1.5", "--back", "1.5"};

  RunResult c = run(cat(cat({"check"}, in), slab));
  ASSERT_EQ(c.code, 0) << c.err;
  std::smatch m;
  const std::regex window(R"(default TF   ([-0-9.e+]+) \.\. ([-0-9.e+]+), iso ([-0-9.e+]+) \(1st)");
  ASSERT_TRUE(std::regex_search(c.out, m, window)) << c.out;
  const double lo = std::stod(m[1]), hi = std::stod(m[2]);
  EXPECT_GE(lo, 30000.0) << c.out;
  EXPECT_LE(hi, 30510.0) << c.out;
  EXPECT_GT(hi - lo, 50.0) << c.out;
  EXPECT_NE(c.out.find("percentiles  1%:"), std::string::npos) << c.out;

  const std::string a = (dir / "default.png").string(), b = (dir / "explicit.png").string();
  const std::vector<std::string> view = {"render", "--cpu", "--fit", "--size", "64"};
  RunResult r1 = run(cat(cat(cat(view, in), slab), {"-o", a}));
  ASSERT_EQ(r1.code, 0) << r1.err;
  RunResult r2 = run(cat(cat(cat(view, in), slab),
                         {"--tf-min", m[1].str(), "--tf-max", m[2].str(), "-o", b}));
  ASSERT_EQ(r2.code, 0) << r2.err;
  auto ia = thinvol::readPngRGBA(a), ib = thinvol::readPngRGBA(b);
  ASSERT_TRUE(ia.ok() && ib.ok());
  EXPECT_LE(thinvol::compareImages(*ia, *ib).rmse, 0.5) << "render's default is check's window";
  double alpha = 0.0;
  for (const auto& p : ia->pixels) alpha += p.a;
  EXPECT_GT(alpha / double(ia->pixels.size()), 0.05) << "the sheet shows";
}

TEST_F(RealValuesCli, CheckCountsNonFiniteVoxels) {
  auto ph = thinvol::makePhantom("dome");
  ASSERT_TRUE(ph.ok());
  std::size_t bad = 0;
  const thinvol::Volume v = thinvol::test::retypedVolume(
      ph->volume, thinvol::VoxelType::F32, [&](int x, int y, int z, double value) {
        if ((x * 7 + y * 3 + z) % 101 != 0) return value / 255.0;
        ++bad;
        return (x % 2) ? std::numeric_limits<double>::quiet_NaN() : HUGE_VAL;
      });
  ASSERT_TRUE(thinvol::saveVolume(v, dir / "float.nrrd").ok());
  ASSERT_TRUE(thinvol::writeMesh(dir / "curved.obj", ph->mesh.curved, ph->mesh.faces).ok());
  ASSERT_TRUE(thinvol::writeMesh(dir / "flat.obj", ph->mesh.flat, ph->mesh.faces).ok());
  RunResult c = run(cat({"check"}, data(dir / "float.nrrd", "curved.obj")));
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("non-finite   " + std::to_string(bad) + " voxels"), std::string::npos)
      << c.out;
  const std::string range = c.out.substr(c.out.find("value range"), 40);
  EXPECT_EQ(range.find("nan"), std::string::npos) << range;
  EXPECT_EQ(range.find("inf"), std::string::npos) << range;
  const std::regex samples(R"(samples      ([0-9]+) finite, ([0-9]+) non-finite)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(c.out, m, samples)) << c.out;
  EXPECT_GT(std::stoll(m[1]), 0);
  EXPECT_GT(std::stoll(m[2]), 0) << "some samples touch the non-finite voxels";
}

}  // namespace
