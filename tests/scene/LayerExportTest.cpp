// The surface-volume export: layers equal the CPU reference's samples,
// recomputed here with the same math from first principles (a brute-force
// fragment search instead of the BVH), and the files on disk read back.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "TestMeshes.hpp"
#include "scene/LayerExport.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol {
namespace {

namespace fs = std::filesystem;

// A random-valued volume (trilinear samples are then all different) and a
// curved sheet inside it with varying front/back.
struct Scene {
  Volume volume;
  Shell shell;
};

Scene makeScene(VoxelType type) {
  Scene s;
  s.volume = Volume(glm::ivec3(24, 20, 18), type);
  s.volume.setSpacing(glm::dvec3(0.9, 1.1, 1.0));
  s.volume.setOrigin(glm::dvec3(-3.0, 2.0, 1.0));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> value(type == VoxelType::I16 ? -900.0 : 0.0, 250.0);
  for (int k = 0; k < 18; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 24; ++i) s.volume.setVoxel(i, j, k, value(rng));
  s.volume.updateStatistics();
  MeshPair m = test::gridPair(8, 6, 14.0, 12.0, [](double u, double v) {
    return glm::dvec3(-1.0 + u, 5.0 + v, 9.0 + 3.0 * std::sin(u / 5.0) + 0.1 * v);
  });
  s.shell = Shell::build(m, 1.0, 1.0);
  for (std::size_t v = 0; v < s.shell.vertexCount(); ++v) {
    s.shell.front[v] = 1.0 + 0.1 * double(v % 7);
    s.shell.back[v] = 2.0 + 0.2 * double(v % 5);
  }
  return s;
}

// The fragment under pixel (i, j) of the --fit view, by testing every face
// (spec §3: pixel centre x = x0 + (i+1/2) w/W, y = y1 - (j+1/2) h/H).
bool fragment(const Shell& s, const Camera& c, int i, int j, Face& face, glm::dvec3& bary) {
  glm::dvec3 lo, hi;
  s.flatBounds(lo, hi);
  glm::dvec2 p(lo.x + (i + 0.5) * (hi.x - lo.x) / c.width,
               hi.y - (j + 0.5) * (hi.y - lo.y) / c.height);
  for (const Face& f : s.mesh.faces) {
    glm::dvec2 a(s.mesh.flat[f[0]]), b(s.mesh.flat[f[1]]), d(s.mesh.flat[f[2]]);
    auto cross = [](glm::dvec2 x, glm::dvec2 y) { return x.x * y.y - x.y * y.x; };
    double area = cross(b - a, d - a);
    glm::dvec3 w(cross(b - p, d - p) / area, cross(d - p, a - p) / area, 0.0);
    w.z = 1.0 - w.x - w.y;
    // Only clearly interior pixels: on an edge, either face is a valid answer.
    if (w.x > 1e-6 && w.y > 1e-6 && w.z > 1e-6) {
      face = f;
      bary = w;
      return true;
    }
  }
  return false;
}

void expectLayersMatchReference(VoxelType type) {
  Scene s = makeScene(type);
  LayerExportOptions o;
  o.layers = 7;
  o.width = 37;
  SurfaceVolume sv = sampleSurfaceVolume(s.volume, s.shell, o);
  Camera cam = layerCamera(s.shell, o);
  ASSERT_EQ(sv.layers.dims(), glm::ivec3(37, cam.height, 7));
  ASSERT_EQ(sv.layers.type(), VoxelType::U16);
  auto [vmin, vmax] = s.volume.valueRange();
  bool raw = type == VoxelType::U8 || type == VoxelType::U16;
  int compared = 0, outside = 0;
  for (int j = 0; j < cam.height; ++j)
    for (int i = 0; i < cam.width; ++i) {
      Face f;
      glm::dvec3 w;
      if (!fragment(s.shell, cam, i, j, f, w)) continue;
      EXPECT_EQ(sv.mask.at(i, j), 255);
      const auto& c = s.shell.mesh.curved;
      glm::dvec3 p = w.x * c[f[0]] + w.y * c[f[1]] + w.z * c[f[2]];
      Frame cp = interpolateFrame(s.shell.frames[f[0]], s.shell.frames[f[1]], s.shell.frames[f[2]],
                                  w, faceNormal(c[f[0]], c[f[1]], c[f[2]]), nullptr);
      glm::dvec3 r = glm::normalize(transformRay(cp, glm::dvec3(0, 0, -1)));
      double front =
          w.x * s.shell.front[f[0]] + w.y * s.shell.front[f[1]] + w.z * s.shell.front[f[2]];
      double back = w.x * s.shell.back[f[0]] + w.y * s.shell.back[f[1]] + w.z * s.shell.back[f[2]];
      for (int k = 0; k < 7; ++k) {
        double t = -front + k * (front + back) / 6.0;  // inclusive ends
        glm::dvec3 q = p + t * r;
        glm::dvec3 idx = s.volume.physicalToIndex(q);
        glm::dvec3 top = glm::dvec3(s.volume.dims() - glm::ivec3(1));
        double expected = 0.0;
        if (glm::all(glm::greaterThanEqual(idx, glm::dvec3(0.0))) &&
            glm::all(glm::lessThanEqual(idx, top))) {
          double v = s.volume.samplePhysical(q);
          expected = raw ? std::round(v) : std::round((v - vmin) / (vmax - vmin) * 65535.0);
        } else {
          ++outside;
        }
        EXPECT_EQ(sv.layers.voxel(i, j, k), expected) << i << "," << j << "," << k;
        ++compared;
      }
    }
  EXPECT_GT(compared, 7 * 37 * cam.height / 2);
  EXPECT_LT(outside, compared / 4);
}

TEST(LayerExport, LayersEqualReferenceSamplesUint8) {
  expectLayersMatchReference(VoxelType::U8);
}
TEST(LayerExport, LayersEqualReferenceSamplesInt16Scaled) {
  expectLayersMatchReference(VoxelType::I16);
}
TEST(LayerExport, LayersEqualReferenceSamplesFloat) {
  expectLayersMatchReference(VoxelType::F32);
}

TEST(LayerExport, OffsetsAndValueMap) {
  EXPECT_EQ(layerOffset(0, 5, 2.0, 6.0), -2.0);
  EXPECT_EQ(layerOffset(4, 5, 2.0, 6.0), 6.0);
  EXPECT_EQ(layerOffset(1, 5, 2.0, 6.0), 0.0);
  EXPECT_EQ(layerOffset(0, 1, 2.0, 6.0), 0.0);
  Volume f(glm::ivec3(2, 1, 1), VoxelType::F32);
  f.setVoxel(0, 0, 0, -1.0);
  f.setVoxel(1, 0, 0, 3.0);
  f.updateStatistics();
  LayerValueMap m = LayerValueMap::forVolume(f);
  EXPECT_EQ(m.apply(-1.0), 0.0);
  EXPECT_EQ(m.apply(3.0), 65535.0);
  EXPECT_EQ(m.apply(9.0), 65535.0);
  Volume u(glm::ivec3(2, 1, 1), VoxelType::U16);
  EXPECT_EQ(LayerValueMap::forVolume(u).apply(1234.0), 1234.0);
}

TEST(LayerExport, FilesReadBack) {
  Scene s = makeScene(VoxelType::U8);
  fs::path dir = fs::temp_directory_path() / ("thinvol-layers-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "layers");
  // A stale layer from an earlier, longer export is removed; other files stay.
  for (const char* stale : {"11.tif", "notes.txt"}) std::ofstream(dir / "layers" / stale) << "x";
  LayerExportOptions o;
  o.layers = 11;
  o.width = 30;
  RenderParams params;
  auto files = exportSurfaceVolume(s.volume, s.shell, params, o, dir);
  ASSERT_TRUE(files.ok()) << files.error().message();
  EXPECT_EQ(files->layers, 11);
  for (int k = 0; k < 11; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%02d.tif", k);
    EXPECT_TRUE(fs::exists(dir / "layers" / name)) << name;
  }
  EXPECT_FALSE(fs::exists(dir / "layers" / "11.tif"));
  EXPECT_TRUE(fs::exists(dir / "layers" / "notes.txt"));
  fs::remove(dir / "layers" / "notes.txt");
  EXPECT_TRUE(fs::exists(dir / "render.png"));
  EXPECT_TRUE(fs::exists(dir / "mask.png"));
  auto back = loadVolume(dir / "layers");
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->type(), VoxelType::U16);
  SurfaceVolume sv = sampleSurfaceVolume(s.volume, s.shell, o);
  ASSERT_EQ(back->dims(), sv.layers.dims());
  for (int k = 0; k < 11; ++k)
    for (int j = 0; j < back->dims().y; ++j)
      for (int i = 0; i < back->dims().x; ++i)
        ASSERT_EQ(back->voxel(i, j, k), sv.layers.voxel(i, j, k)) << i << "," << j << "," << k;
  auto mask = readPngGray(dir / "mask.png");
  ASSERT_TRUE(mask.ok());
  EXPECT_EQ(mask->pixels, sv.mask.pixels);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace thinvol
