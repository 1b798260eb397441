// The papyrus phantom's two 180° folds on the GPU: the thin view (--fit,
// mip and dvr with the sheet window) shows the sheet everywhere M_flat is,
// with no holes along the folds: at most 0.5 % of the pixels inside the
// sheet (two pixels in from its edges, where the sheet fades out) are black.
// Also for a coarse mesh whose folds are spanned by one face between two
// vertices with opposite normals (+z and -z, the layers' own), where the
// interpolated normal cancels and the frame falls back to the face normal;
// there GPU and CPU also agree.
#include <gtest/gtest.h>

#include <map>

#include "MarchTestUtil.hpp"
#include "RendererTestUtil.hpp"
#include "renderer/Renderer.hpp"
#include "scene/CpuRenderer.hpp"

namespace thinvol::gpu {
namespace {

using namespace thinvol::test;

// The phantom's (u, v) grid with every third layer column, no column inside
// a fold, every second row; the fold's two boundary columns get the normals
// of their layers (opposite), and the frames are rebuilt from them.
Shell coarseFoldShell(const Phantom& ph, double frontBack) {
  const MeshPair& m = ph.mesh;
  std::map<double, int> colOf, rowOf;
  for (const glm::dvec3& f : m.flat) colOf[f.x], rowOf[f.y];
  int c = 0, r = 0;
  for (auto& [x, i] : colOf) i = c++;
  for (auto& [y, j] : rowOf) j = r++;
  std::vector<int> grid(std::size_t(c) * r, -1);
  for (std::size_t v = 0; v < m.flat.size(); ++v)
    grid[std::size_t(rowOf[m.flat[v].y]) * c + colOf[m.flat[v].x]] = int(v);
  auto at = [&](int i, int j) { return grid[std::size_t(j) * c + i]; };
  // A layer column has the curved z of a neighbouring column.
  std::vector<double> z(static_cast<std::size_t>(c));
  for (int i = 0; i < c; ++i) z[std::size_t(i)] = m.curved[std::size_t(at(i, 0))].z;
  auto layer = [&](int i) {
    return (i > 0 && std::abs(z[std::size_t(i)] - z[std::size_t(i - 1)]) < 1e-9) ||
           (i + 1 < c && std::abs(z[std::size_t(i)] - z[std::size_t(i + 1)]) < 1e-9);
  };
  std::vector<int> cols;
  for (int i = 0; i < c; ++i) {
    if (!layer(i)) continue;
    const bool boundary = i == 0 || i + 1 == c || !layer(i - 1) || !layer(i + 1);
    if (boundary || i % 3 == 0) cols.push_back(i);
  }
  std::vector<int> rows;
  for (int j = 0; j < r; j += 2) rows.push_back(j);
  if (rows.back() != r - 1) rows.push_back(r - 1);

  MeshPair out;
  std::map<int, std::uint32_t> index;  // old vertex -> new
  for (int j : rows)
    for (int i : cols) {
      const int v = at(i, j);
      index[v] = std::uint32_t(out.curved.size());
      out.curved.push_back(m.curved[std::size_t(v)]);
      out.flat.push_back(m.flat[std::size_t(v)]);
    }
  const std::size_t nc = cols.size();
  for (std::size_t b = 0; b + 1 < rows.size(); ++b)
    for (std::size_t a = 0; a + 1 < nc; ++a) {
      const std::uint32_t p = std::uint32_t(b * nc + a), q = p + 1;
      const std::uint32_t s = std::uint32_t(p + nc), t = s + 1;
      out.faces.push_back({p, q, t});
      out.faces.push_back({p, t, s});
    }
  Shell shell = Shell::build(std::move(out), frontBack, frontBack);
  // Fold boundary columns: the normal of the next column into their layer.
  int folds = 0;
  for (std::size_t a = 0; a < nc; ++a) {
    const bool foldAfter = a + 1 < nc && !layer(cols[a] + 1);
    const bool foldBefore = a > 0 && !layer(cols[a] - 1);
    if (!foldAfter && !foldBefore) continue;
    ++folds;
    const std::size_t from = foldAfter ? a - 1 : a + 1;
    for (std::size_t b = 0; b < rows.size(); ++b)
      shell.normals[b * nc + a] = shell.normals[b * nc + from];
  }
  EXPECT_EQ(folds, 4) << "two folds, two boundary columns each";
  // Each fold face spans two vertices with opposite normals: the
  // interpolated normal cancels halfway across it.
  for (std::size_t a = 0; a + 1 < nc; ++a) {
    if (layer(cols[a] + 1)) continue;
    for (std::size_t b = 0; b < rows.size(); ++b)
      EXPECT_LT(glm::dot(shell.normals[b * nc + a], shell.normals[b * nc + a + 1]), -0.999);
  }
  shell.frames =
      vertexFrames(shell.mesh, shell.adjacency, shell.normals, shell.fallbacks, shell.tolerances);
  return shell;
}

class PapyrusFoldsTest : public ValidatedRendererTest {
 protected:
  // Black pixels (luminance < 0.02) inside the sheet, as a share of them.
  static double holeFraction(const ImageRGBA& img, int margin) {
    int inside = 0, black = 0;
    for (int y = margin; y < img.height - margin; ++y)
      for (int x = margin; x < img.width - margin; ++x) {
        ++inside;
        if (img.at(x, y).r < 0.02f) ++black;
      }
    return double(black) / double(std::max(1, inside));
  }
  void expectNoHoles(const Phantom& ph, const Shell& shell, const std::string& name,
                     bool compareCpu) {
    ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
    ASSERT_TRUE(renderer_->setShell(shell).ok());
    const Camera cam = fitCamera(shell, ph.meta.fitWidth);
    for (RenderMode m : {RenderMode::Mip, RenderMode::Dvr}) {
      RenderParams p = phantomParams(ph, m);
      p.tfMin = 60.0;  // config/render.toml's "sheet" window: the body shows too
      p.tfMax = 250.0;
      auto gpu = renderer_->renderThin(cam, p);
      ASSERT_TRUE(gpu.ok());
      const double holes = holeFraction(*gpu, 2);
      std::printf("  %-28s %s: black inside the sheet %.3f %%\n", name.c_str(),
                  std::string(toString(m)).c_str(), 100.0 * holes);
      EXPECT_LE(holes, 0.005) << name << " " << toString(m);
      if (compareCpu) {
        ImageDiff d = compareImages(*gpu, renderThinCpu(ph.volume, shell, cam, p, {}));
        std::printf("  %-28s %s: gpu vs cpu rmse %.3f max %.2f (8-bit units)\n", name.c_str(),
                    std::string(toString(m)).c_str(), d.rmse, d.maxAbs);
        EXPECT_LE(d.rmse, 2.0) << name;
      }
    }
  }
};

TEST_F(PapyrusFoldsTest, PhantomMeshHasNoHoles) {
  const Phantom& ph = cachedPhantom("papyrus");
  expectNoHoles(ph, phantomShell(ph), "papyrus", false);
}

TEST_F(PapyrusFoldsTest, CoarseMeshWithOppositeFoldNormalsHasNoHoles) {
  const Phantom& ph = cachedPhantom("papyrus");
  // The fold's chord lies 7 mm (the radius) from its apex: reach past it.
  Shell shell = coarseFoldShell(ph, 9.0);
  expectNoHoles(ph, shell, "papyrus_coarse_folds", true);
}

}  // namespace
}  // namespace thinvol::gpu
