// Frames of several views: multiview stereo against two single-view renders
// and the CPU reference, the two-pass path, asymmetric (OpenXR) frusta, the
// unchanged-frame skip, partial uploads of an M_curv edit, --backface. The
// validation layer is on and any message fails the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "RendererTestUtil.hpp"
#include "TestPhantoms.hpp"
#include "renderer/Renderer.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::gpu {
namespace {

// Bounds in 8-bit units (issue 3): stereo vs single views <= 1, GPU vs CPU <= 2.
constexpr double kMaxRmseSame = 1.0;
constexpr double kMaxRmseCpu = 2.0;

RenderParams phantomParams(const Phantom& ph, RenderMode m) {
  RenderParams p;
  p.mode = m;
  p.tfMin = ph.meta.tfMin;
  p.tfMax = ph.meta.tfMax;
  p.iso = ph.meta.iso;
  return p;
}

// A perspective view of M_flat from +z, slightly oblique.
Camera thinPerspective(const Shell& shell, int width, int height) {
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  Camera cam;
  cam.width = width;
  cam.height = height;
  const glm::dvec3 c = 0.5 * (lo + hi);
  const double extent = std::max(hi.x - lo.x, hi.y - lo.y);
  cam.target = c;
  cam.eye = c + glm::dvec3(0.1 * extent, -0.15 * extent, 1.3 * extent);
  cam.fovYDegrees = 45.0;
  return cam;
}

double covered(const ImageRGBA& img) {
  return double(std::count_if(img.pixels.begin(), img.pixels.end(),
                              [](const glm::vec4& c) { return c.a > 0.0f; })) /
         double(img.pixels.size());
}

ImageDiff diffAndKeep(const ImageRGBA& a, const ImageRGBA& b, const std::string& name,
                      double bound) {
  ImageDiff d = compareImages(a, b);
  std::printf("  %-36s rmse %.3f  max %6.2f (8-bit units)\n", name.c_str(), d.rmse, d.maxAbs);
  if (d.rmse > bound) {
    (void)writePng(test::testOutputDir() / (name + "_a.png"), a);
    (void)writePng(test::testOutputDir() / (name + "_b.png"), b);
  }
  return d;
}

class ViewsTest : public test::ValidatedRendererTest {
 protected:
  // Both eyes of a stereo pair (±ipd/2 along the camera's right, parallel
  // axes), multiview and two-pass, against one-view frames and the CPU.
  void expectStereo(const Volume& volume, const Shell& shell, FrameKind kind, const Camera& centre,
                    const RenderParams& p, double ipd, const std::string& name) {
    ASSERT_TRUE(renderer_->setVolume(volume).ok());
    ASSERT_TRUE(renderer_->setShell(shell).ok());
    const Camera left = centre.shifted(-0.5 * ipd), right = centre.shifted(0.5 * ipd);
    Frame f{kind, {left, right}, p, true};
    FrameStats multiStats, twoStats;
    auto multi = renderer_->renderViews(f, &multiStats);
    ASSERT_TRUE(multi.ok()) << multi.error().message();
    EXPECT_FALSE(multiStats.reused);
    f.multiview = false;
    auto two = renderer_->renderViews(f, &twoStats);
    ASSERT_TRUE(two.ok()) << two.error().message();
    EXPECT_FALSE(twoStats.reused) << "multiview is one of the frame's inputs";
    std::printf("  %s: multiview %.2f ms, two-pass %.2f ms (GPU)\n", name.c_str(), multiStats.gpuMs,
                twoStats.gpuMs);
    const Camera eyes[2] = {left, right};
    for (int e = 0; e < 2; ++e) {
      const std::string eye = name + (e == 0 ? "_left" : "_right");
      auto single = renderer_->renderViews(Frame{kind, {eyes[e]}, p}).value();
      EXPECT_GT(covered(single[0]), 0.02) << eye << ": nothing drawn";
      EXPECT_LE(diffAndKeep((*multi)[e], single[0], eye + "_multiview", kMaxRmseSame).rmse,
                kMaxRmseSame);
      EXPECT_LE(diffAndKeep((*two)[e], single[0], eye + "_twopass", kMaxRmseSame).rmse,
                kMaxRmseSame);
      ImageRGBA cpu = kind == FrameKind::Thin ? renderThinCpu(volume, shell, eyes[e], p)
                                              : renderClassicalCpu(volume, &shell, eyes[e], p);
      EXPECT_LE(diffAndKeep((*multi)[e], cpu, eye + "_cpu", kMaxRmseCpu).rmse, kMaxRmseCpu);
    }
    // The eyes see different images (the offset is applied).
    EXPECT_GT(compareImages((*multi)[0], (*multi)[1]).rmse, 1.0) << name;
  }
};

TEST_F(ViewsTest, ThinStereoMultiviewEqualsSingleViewsAndCpu) {
  const Phantom& ph = test::cachedPhantom("dome");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  Camera cam = thinPerspective(shell, 96, 72);
  const double ipd = 0.08 * glm::length(cam.eye - cam.target);
  for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso})
    expectStereo(ph.volume, shell, FrameKind::Thin, cam, phantomParams(ph, m), ipd,
                 "dome_thin_stereo_" + std::string(toString(m)));
}

TEST_F(ViewsTest, ClassicalStereoMultiviewEqualsSingleViewsAndCpu) {
  const Phantom& ph = test::cachedPhantom("scroll");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  Camera cam = test::classicalTestCamera(ph.volume);
  const double ipd = 0.05 * glm::length(cam.eye - cam.target);
  expectStereo(ph.volume, shell, FrameKind::Classical, cam, phantomParams(ph, RenderMode::Dvr), ipd,
               "scroll_classical_stereo");
}

// OpenXR eyes: a pose (quaternion) and an asymmetric XrFovf per eye.
TEST_F(ViewsTest, AsymmetricFrustaMatchCpuReference) {
  const Phantom& ph = test::cachedPhantom("dome");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  const Camera ref = thinPerspective(shell, 80, 64);
  // The orientation that looks from ref.eye at ref.target (view along -z).
  const glm::dvec3 f = ref.forward(), r = ref.right(), u = ref.trueUp();
  const glm::dquat q = glm::quat_cast(glm::dmat3(r, u, -f));
  const FovAngles fovs[2] = {{-0.45, 0.35, 0.40, -0.42}, {-0.35, 0.45, 0.40, -0.42}};
  std::vector<Camera> eyes;
  for (int e = 0; e < 2; ++e)
    eyes.push_back(Camera::fromPose(ref.eye + r * (e == 0 ? -1.0 : 1.0), q, fovs[e], 80, 64));
  EXPECT_NEAR(glm::length(eyes[0].forward() - f), 0.0, 1e-12);
  // A symmetric XrFovf is the symmetric camera.
  Camera sym = ref;
  const double tanY = std::tan(0.5 * glm::radians(ref.fovYDegrees));
  const double ax = std::atan(tanY * 80.0 / 64.0), ay = std::atan(tanY);
  sym.fov = FovAngles{-ax, ax, ay, -ay};
  const glm::dvec2 p0 = ref.project(ref.target + 3.0 * u + 2.0 * r);
  const glm::dvec2 p1 = sym.project(ref.target + 3.0 * u + 2.0 * r);
  EXPECT_NEAR(glm::length(p0 - p1), 0.0, 1e-9);
  const Ray ray = eyes[0].pixelRay(7, 50);
  const glm::dvec2 back = eyes[0].project(ray.origin + 10.0 * ray.direction);
  EXPECT_NEAR(back.x, 7.5, 1e-9);
  EXPECT_NEAR(back.y, 50.5, 1e-9);

  const RenderParams p = phantomParams(ph, RenderMode::Dvr);
  auto views = renderer_->renderViews(Frame{FrameKind::Thin, eyes, p}).value();
  for (int e = 0; e < 2; ++e) {
    ImageRGBA cpu = renderThinCpu(ph.volume, shell, eyes[e], p);
    EXPECT_GT(covered(cpu), 0.05);
    EXPECT_LE(
        diffAndKeep(views[e], cpu, "dome_asymmetric_eye" + std::to_string(e), kMaxRmseCpu).rmse,
        kMaxRmseCpu);
  }
  auto classical = renderer_->renderViews(Frame{FrameKind::Classical, eyes, p}).value();
  ImageRGBA cpu = renderClassicalCpu(ph.volume, &shell, eyes[1], p);
  EXPECT_LE(diffAndKeep(classical[1], cpu, "dome_asymmetric_classical", kMaxRmseCpu).rmse,
            kMaxRmseCpu);
}

// A frame whose inputs did not change is not rendered again; any change is.
TEST_F(ViewsTest, UnchangedFrameIsNotRenderedAgain) {
  const Phantom& ph = test::cachedPhantom("dome");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  const Camera cam = thinPerspective(shell, 64, 48);
  RenderParams p = phantomParams(ph, RenderMode::Dvr);
  Frame f{FrameKind::Thin, {cam.shifted(-1.0), cam.shifted(1.0)}, p};
  auto first = renderer_->renderFrame(f);
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(first->reused);
  const ImageRGBA before = renderer_->readView(1).value();
  const std::uint64_t n0 = renderer_->rendersIssued();
  for (int i = 0; i < 100; ++i) {
    auto st = renderer_->renderFrame(f);
    ASSERT_TRUE(st.ok());
    EXPECT_TRUE(st->reused);
  }
  EXPECT_EQ(renderer_->rendersIssued(), n0) << "100 unchanged frames";
  EXPECT_EQ(compareImages(renderer_->readView(1).value(), before).maxAbs, 0.0);

  auto expectRendered = [&](const Frame& g, const char* what) {
    const std::uint64_t n = renderer_->rendersIssued();
    auto st = renderer_->renderFrame(g);
    ASSERT_TRUE(st.ok());
    EXPECT_FALSE(st->reused) << what;
    EXPECT_EQ(renderer_->rendersIssued(), n + 1) << what;
  };
  Frame g = f;
  g.views[1].eye.x += 1e-3;
  expectRendered(g, "a moved eye");
  g.params.tfMax -= 1.0;
  expectRendered(g, "a changed transfer function");
  g.multiview = false;
  expectRendered(g, "the two-pass path");
  shell.front[3] *= 1.5;
  ASSERT_TRUE(renderer_->updateShellVertices(shell, 3, 1).ok());
  expectRendered(g, "an edited vertex");
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  expectRendered(g, "a new volume and shell");
  renderer_->invalidate();
  expectRendered(g, "invalidate()");
  Frame one{FrameKind::Thin, {g.views[0]}, g.params};
  expectRendered(one, "one view instead of two");
  auto again = renderer_->renderFrame(one);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->reused);
}

// An edit of M_curv (curved positions of a range of vertices) uploaded as
// that vertex range and the range of faces touching it gives the image of a
// full re-upload, in the thin and the classical view.
TEST_F(ViewsTest, PartialCurvedEditEqualsFullUpload) {
  const Phantom& ph = test::cachedPhantom("papyrus");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  const Camera thinCam = thinPerspective(shell, 80, 60);
  const Camera classicalCam = test::classicalTestCamera(ph.volume);
  const RenderParams p = phantomParams(ph, RenderMode::Dvr);
  const ImageRGBA thin0 = renderer_->renderThin(thinCam, p).value();
  const std::uint32_t n = std::uint32_t(shell.vertexCount());
  const std::uint32_t first = n / 3, count = n / 4;
  for (std::uint32_t i = first; i < first + count; ++i)
    shell.mesh.curved[i] += 0.6 * shell.normals[i];
  std::uint32_t f0 = std::uint32_t(shell.mesh.faces.size()), f1 = 0;
  for (std::uint32_t f = 0; f < shell.mesh.faces.size(); ++f)
    for (auto v : shell.mesh.faces[f])
      if (v >= first && v < first + count) {
        f0 = std::min(f0, f);
        f1 = std::max(f1, f + 1);
      }
  ASSERT_LT(f0, f1);
  ASSERT_TRUE(renderer_->updateShellVertices(shell, first, count).ok());
  ASSERT_TRUE(renderer_->updateShellFaces(shell, f0, f1 - f0).ok());
  const ImageRGBA thinPartial = renderer_->renderThin(thinCam, p).value();
  const ImageRGBA classicalPartial = renderer_->renderClassical(classicalCam, p).value();
  EXPECT_GT(compareImages(thinPartial, thin0).rmse, 0.1) << "the edit changes the image";
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  EXPECT_EQ(compareImages(renderer_->renderThin(thinCam, p).value(), thinPartial).maxAbs, 0.0);
  EXPECT_EQ(
      compareImages(renderer_->renderClassical(classicalCam, p).value(), classicalPartial).maxAbs,
      0.0);
}

// --backface: the --fit framing seen from -z (the inside of the sheet).
TEST_F(ViewsTest, BackfaceMatchesCpuReference) {
  for (const char* name : {"dome", "papyrus"}) {
    const Phantom& ph = test::cachedPhantom(name);
    Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
    ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
    ASSERT_TRUE(renderer_->setShell(shell).ok());
    glm::dvec3 lo, hi;
    shell.flatBounds(lo, hi);
    Camera cam = Camera::fit(lo, hi, 96, Camera::fitHeight(lo, hi, 96));
    cam.eye.z = -cam.eye.z;  // as ViewOptions' --backface with --fit
    Camera persp = thinPerspective(shell, 80, 60);
    persp.eye.z = 2.0 * persp.target.z - persp.eye.z;
    for (const Camera& c : {cam, persp})
      for (RenderMode m : {RenderMode::Dvr, RenderMode::Iso}) {
        const RenderParams p = phantomParams(ph, m);
        ImageRGBA gpu = renderer_->renderThin(c, p).value();
        ImageRGBA cpu = renderThinCpu(ph.volume, shell, c, p);
        EXPECT_GT(covered(cpu), 0.01);
        const std::string label = std::string(name) + "_backface_" +
                                  (c.kind == Camera::Kind::Orthographic ? "fit_" : "persp_") +
                                  std::string(toString(m));
        EXPECT_LE(diffAndKeep(gpu, cpu, label, kMaxRmseCpu).rmse, kMaxRmseCpu);
      }
  }
}

TEST_F(ViewsTest, BadFramesAreErrors) {
  const Phantom& ph = test::cachedPhantom("dome");
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  ASSERT_TRUE(renderer_->setVolume(ph.volume).ok());
  ASSERT_TRUE(renderer_->setShell(shell).ok());
  Camera a = thinPerspective(shell, 32, 32), b = a;
  b.width = 40;
  EXPECT_FALSE(renderer_->renderFrame(Frame{FrameKind::Thin, {}, {}}).ok());
  EXPECT_FALSE(renderer_->renderFrame(Frame{FrameKind::Thin, {a, b}, {}}).ok());
  EXPECT_FALSE(renderer_->renderFrame(Frame{FrameKind::Thin, {a, a, a}, {}}).ok());
}

}  // namespace
}  // namespace thinvol::gpu
