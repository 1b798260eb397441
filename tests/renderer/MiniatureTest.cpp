// The world-in-miniature of a thin frame (Frame::miniature): the classical
// view of the volume placed beside or behind/in front of the panel by a
// similarity, with a pedestal and the box's outline, composited per pixel by
// distance along the ray. Checked against the two separate renders (the thin
// view alone, the classical view at the transformed camera) composited on
// the CPU with a double-precision ordering of the same analytic pieces. The
// validation layer is on and any message fails the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "MiniatureReference.hpp"
#include "RendererTestUtil.hpp"
#include "TestPhantoms.hpp"
#include "renderer/Renderer.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::gpu {
namespace {

using namespace minitest;

RenderParams dvrParams(const Phantom& ph) {
  RenderParams p;
  p.mode = RenderMode::Dvr;
  p.tfMin = ph.meta.tfMin;
  p.tfMax = ph.meta.tfMax;
  p.iso = ph.meta.iso;
  return p;
}

class MiniatureTest : public test::ValidatedRendererTest {
 protected:
  void SetUp() override {
    test::ValidatedRendererTest::SetUp();
    if (!renderer_) return;
    ph_ = &test::cachedPhantom("scroll");
    shell_ = Shell::build(ph_->mesh, ph_->meta.front, ph_->meta.back);
    ASSERT_TRUE(renderer_->setVolume(ph_->volume).ok());
    ASSERT_TRUE(renderer_->setShell(shell_).ok());
    // The scroll's M_flat is a strip (641 x 75 mm): the view looks at its
    // right end from above (+z), a little oblique, the panel in its upper
    // part and the space below the panel in its lower part.
    glm::dvec3 lo, hi;
    shell_.flatBounds(lo, hi);
    h_ = hi.y - lo.y;
    anchor_ = glm::dvec3(hi.x, 0.5 * (lo.y + hi.y), 0.0);
    cam_.width = 96;
    cam_.height = 64;
    cam_.target = at(-0.6, -0.6, 0.0);
    cam_.eye = cam_.target + glm::dvec3(0.0, -0.2 * h_, 2.5 * h_);
    cam_.fovYDegrees = 50.0;
    params_ = dvrParams(*ph_);
    // The thin view in mip from 0: the whole sheet is seen (not only its
    // ink), so the panel covers its rectangle.
    thinParams_ = params_;
    thinParams_.mode = RenderMode::Mip;
    thinParams_.tfMin = 0.0;
  }

  // The volume, its largest extent scaled to `size`, rotated by R, centred at `centre`.
  glm::dmat4 placement(const glm::dvec3& centre, double size, const glm::dmat4& R) const {
    const glm::dvec3 a = ph_->volume.indexToPhysical(glm::dvec3(0.0));
    const glm::dvec3 b = ph_->volume.indexToPhysical(glm::dvec3(ph_->volume.dims() - 1));
    const glm::dvec3 e = glm::abs(b - a);
    const double s = size / std::max({e.x, e.y, e.z});
    return glm::translate(glm::dmat4(1.0), centre) * R *
           glm::scale(glm::dmat4(1.0), glm::dvec3(s)) *
           glm::translate(glm::dmat4(1.0), -ph_->volume.center());
  }
  static glm::dmat4 tilt() {
    return glm::rotate(glm::dmat4(1.0), glm::radians(35.0), glm::dvec3(0, 0, 1)) *
           glm::rotate(glm::dmat4(1.0), glm::radians(-55.0), glm::dvec3(1, 0, 0));
  }

  Miniature miniature(const glm::dmat4& worldFromVolume) const {
    Miniature m;
    m.worldFromVolume = worldFromVolume;
    m.params = params_;
    m.outline = false;
    return m;
  }
  ImageRGBA render(const Frame& f) {
    auto img = renderer_->renderViews(f, &stats_);
    EXPECT_TRUE(img.ok()) << img.error().message();
    return img.ok() ? (*img)[0] : ImageRGBA(cam_.width, cam_.height);
  }
  ImageRGBA thinAlone() { return thinAlone(cam_); }
  ImageRGBA thinAlone(const Camera& c) { return render(Frame{FrameKind::Thin, {c}, thinParams_}); }
  ImageRGBA miniAlone(const Miniature& m) {
    return *renderer_->renderClassical(cam_.transformed(glm::inverse(m.worldFromVolume)), m.params);
  }
  ImageRGBA withMiniature(const Miniature& m) {
    Frame f{FrameKind::Thin, {cam_}, thinParams_};
    f.miniature = m;
    return render(f);
  }

  // A point in units of the panel's height from the middle of its right edge.
  glm::dvec3 at(double x, double y, double z) const { return anchor_ + h_ * glm::dvec3(x, y, z); }
  glm::dmat4 beside() const { return placement(at(-0.8, -1.2, 0.0), 0.6 * h_, tilt()); }

  const Phantom* ph_ = nullptr;
  Shell shell_;
  glm::dvec3 anchor_{0.0};
  double h_ = 1.0;
  Camera cam_;
  RenderParams params_, thinParams_;
  FrameStats stats_;  // render()'s
};

TEST_F(MiniatureTest, BesideThePanelEqualsThinPlusClassicalAtTheTransformedCamera) {
  const Miniature m = miniature(beside());
  const ImageRGBA thin = thinAlone(), mini = miniAlone(m), got = withMiniature(m);
  int overlap = 0;
  ImageRGBA sum(cam_.width, cam_.height);
  for (std::size_t k = 0; k < sum.pixels.size(); ++k) {
    overlap += thin.pixels[k].a > 0.0f && mini.pixels[k].a > 0.0f;
    sum.pixels[k] = thin.pixels[k] + mini.pixels[k];
  }
  const double n = double(sum.pixels.size());
  std::printf("  panel %.1f%%, miniature %.1f%% of the pixels, overlap %d\n",
              100.0 * countCovered(thin) / n, 100.0 * countCovered(mini) / n, overlap);
  ASSERT_EQ(overlap, 0) << "the placement must keep them apart on screen";
  EXPECT_GT(countCovered(thin), int(0.1 * n));
  EXPECT_GT(countCovered(mini), int(0.02 * n));
  const ImageDiff d = compareImages(got, sum);
  std::printf("  composite vs thin + classical: rmse %.4f max %.3f (8-bit units)\n", d.rmse,
              d.maxAbs);
  EXPECT_LE(d.rmse, 1.0);
  // The miniature changed the picture (it is not the thin view alone).
  EXPECT_GT(compareImages(got, thin).rmse, 1.0);
}

// The two passes share one pre-integration table: with different windows
// the thin view keeps its table and the miniature marches without one.
TEST_F(MiniatureTest, PreintegratedThinViewKeepsItsTable) {
  Miniature m = miniature(beside());
  m.params.preintegrated = true;
  m.params.tfMax = 0.5 * (params_.tfMin + params_.tfMax);
  const RenderParams thinParams = thinParams_;
  thinParams_ = params_;
  thinParams_.tfMin = 0.0;  // the whole sheet
  thinParams_.preintegrated = true;
  const ImageRGBA thin = thinAlone();
  RenderParams plain = m.params;
  plain.preintegrated = false;
  const ImageRGBA mini =
      *renderer_->renderClassical(cam_.transformed(glm::inverse(m.worldFromVolume)), plain);
  const ImageRGBA got = withMiniature(m);
  thinParams_ = thinParams;
  ImageRGBA sum(cam_.width, cam_.height);
  for (std::size_t k = 0; k < sum.pixels.size(); ++k)
    sum.pixels[k] = thin.pixels[k] + mini.pixels[k];
  EXPECT_GT(countCovered(mini), 20);
  EXPECT_GT(countCovered(thin), int(0.1 * thin.pixels.size()));
  const ImageDiff d = compareImages(got, sum);
  std::printf("  pre-integrated thin + miniature: rmse %.4f max %.3f\n", d.rmse, d.maxAbs);
  EXPECT_LE(d.rmse, 1.0);
}

// The classical pass writes only the box's rectangle on screen: off screen
// nothing of it, around the eye (corners behind it) the whole image.
TEST_F(MiniatureTest, OffScreenAndAroundTheEye) {
  const ImageRGBA thin = thinAlone();
  const Miniature off = miniature(placement(at(6.0, -1.2, 0.0), 0.6 * h_, tilt()));
  EXPECT_EQ(compareImages(withMiniature(off), thin).maxAbs, 0.0);
  // The cheap path: the thin pass straight into the target.
  EXPECT_FALSE(stats_.miniatureComposited);
  EXPECT_EQ(stats_.miniatureArea, glm::ivec4(0));
  // Behind the eye's plane (the user turned away): the cheap path too.
  {
    const Miniature behind =
        miniature(placement(cam_.eye + 1.5 * h_ * (cam_.eye - cam_.target) /
                                           glm::length(cam_.eye - cam_.target),
                            0.6 * h_, tilt()));
    EXPECT_EQ(compareImages(withMiniature(behind), thin).maxAbs, 0.0);
    EXPECT_FALSE(stats_.miniatureComposited) << "wholly behind the eye";
  }
  // Off screen but for its pedestal, reaching back under the panel: composited.
  {
    Miniature ped = miniature(placement(at(6.0, -1.2, 0.0), 0.6 * h_, glm::dmat4(1.0)));
    const glm::dvec3 c = ph_->volume.center();
    const double L = h_ / glm::length(glm::dvec3(ped.worldFromVolume[0]));  // h_ in volume mm
    ped.pedestal = Box{c + glm::dvec3(-7.5 * L, -0.6 * L, -0.5 * L),
                       c + glm::dvec3(-5.5 * L, 0.6 * L, -0.3 * L)};
    const ImageRGBA pedGot = withMiniature(ped);
    EXPECT_TRUE(stats_.miniatureComposited);
    EXPECT_EQ(stats_.miniatureArea, glm::ivec4(0)) << "the box is off screen";
    const ImageRGBA want =
        cpuComposite(cam_, ph_->volume, ped, thin, ImageRGBA(cam_.width, cam_.height));
    const ImageDiff d = compareImages(pedGot, want);
    std::printf(
        "  only the pedestal on screen: vs the thin view rmse %.3f, vs the CPU composite %.4f\n",
        compareImages(pedGot, thin).rmse, d.rmse);
    EXPECT_GT(compareImages(pedGot, thin).rmse, 1.0) << "the pedestal is in view";
    EXPECT_LE(d.rmse, 1.0);
  }
  // The eye inside the box, the panel beyond it.
  const Miniature around =
      miniature(placement(cam_.eye - glm::dvec3(0.0, 0.0, 0.3 * h_), 2.0 * h_, glm::dmat4(1.0)));
  const ImageRGBA mini = miniAlone(around), got = withMiniature(around);
  EXPECT_TRUE(stats_.miniatureComposited);
  EXPECT_GT(countCovered(mini), int(0.3 * mini.pixels.size()));
  const ImageDiff d = compareImages(got, cpuComposite(cam_, ph_->volume, around, thin, mini));
  std::printf("  around the eye: miniature %d pixels, vs the CPU composite rmse %.4f\n",
              countCovered(mini), d.rmse);
  EXPECT_LE(d.rmse, 1.0);
  EXPECT_GT(compareImages(got, thin).rmse, 1.0);
}

TEST_F(MiniatureTest, BehindThePanelVersusInFrontOfIt) {
  ImageRGBA results[2];
  const ImageRGBA thin = thinAlone();
  for (int front = 0; front < 2; ++front) {
    // Over the panel's lower edge on screen, wholly above or below its plane.
    const Miniature m = miniature(placement(at(-0.8, -0.5, front ? 0.8 : -0.8), 0.8 * h_, tilt()));
    const ImageRGBA mini = miniAlone(m), got = withMiniature(m);
    int overlap = 0, bad = 0;
    double sum2 = 0.0;
    for (int j = 0; j < cam_.height; ++j)
      for (int i = 0; i < cam_.width; ++i) {
        const glm::vec4 t = thin.at(i, j), c = mini.at(i, j);
        if (t.a <= 0.0f || c.a <= 0.0f) continue;
        ++overlap;
        const glm::vec4 want = front ? over(c, t) : over(t, c);
        const double e = maxAbs(got.at(i, j), want);
        sum2 += e * e;
        bad += e > 1.0;
      }
    const double rmse = overlap ? std::sqrt(sum2 / overlap) : 0.0;
    std::printf("  %s: %d overlapping pixels, max-channel rmse %.4f, %d off by > 1/255\n",
                front ? "in front" : "behind", overlap, rmse, bad);
    EXPECT_GT(overlap, 40);
    EXPECT_LE(rmse, 1.0);
    EXPECT_EQ(bad, 0);
    // And everywhere: the CPU's ordering of the same pieces.
    const ImageDiff all = compareImages(got, cpuComposite(cam_, ph_->volume, m, thin, mini));
    EXPECT_LE(all.rmse, 1.0) << (front ? "in front" : "behind");
    results[front] = got;
  }
  const ImageDiff d = compareImages(results[0], results[1]);
  std::printf("  behind vs in front: rmse %.3f (8-bit units)\n", d.rmse);
  EXPECT_GT(d.rmse, 2.0) << "the order must matter";
}

TEST_F(MiniatureTest, PedestalOccludesWhereNearerAndIsOccludedWhereFarther) {
  // No rotation: the volume's z is the world's, towards the eye. The
  // pedestal spans the volume's upper half (+y) and reaches up over the
  // panel; once above the volume and the panel (nearer the eye), once below both.
  const glm::dmat4 T = placement(at(-0.8, -1.2, 0.0), 0.6 * h_, glm::dmat4(1.0));
  const Volume& v = ph_->volume;
  const glm::dvec3 a = v.indexToPhysical(glm::dvec3(0.0)),
                   b = v.indexToPhysical(glm::dvec3(v.dims() - 1));
  const glm::dvec3 lo = glm::min(a, b), hi = glm::max(a, b), mid = 0.5 * (lo + hi);
  const double L = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const ImageRGBA thin = thinAlone();
  const glm::vec4 top(glm::vec3(pedestalColor({0.0, 0.0, 1.0})), 1.0f);
  std::printf("  pedestal top face: grey %.4f\n", top.r);
  EXPECT_GT(top.r, 0.3f);
  EXPECT_LT(top.r, 1.0f);
  for (int nearer = 0; nearer < 2; ++nearer) {
    Miniature m = miniature(T);
    const double z0 = nearer ? hi.z + 0.05 * L : lo.z - 0.15 * L;
    m.pedestal = Box{{lo.x + 0.2 * L, mid.y, z0}, {hi.x - 0.2 * L, hi.y + 1.5 * L, z0 + 0.1 * L}};
    const ImageRGBA mini = miniAlone(m), got = withMiniature(m);
    int overVolume = 0, overPanel = 0, topFace = 0, okVolume = 0, okPanel = 0, okTop = 0;
    for (int j = 0; j < cam_.height; ++j)
      for (int i = 0; i < cam_.width; ++i) {
        const PixelPieces p = pieces(cam_, i, j, v, m);
        if (!p.pedestal) continue;
        const glm::vec4 ped(glm::vec3(pedestalColor(p.pedestalNormal)), 1.0f);
        const glm::vec4 g = got.at(i, j);
        // The top face, where nothing is in front of it: the lit grey itself.
        if (p.pedestalNormal.z == 1.0 &&
            (nearer || (mini.at(i, j).a == 0.0f && thin.at(i, j).a == 0.0f))) {
          ++topFace;
          okTop += maxAbs(g, top) <= 1.0;
        }
        if (mini.at(i, j).a > 0.0f) {
          ++overVolume;
          ASSERT_EQ(nearer != 0, p.tPedestal < p.tBox) << "the placement orders them";
          const glm::vec4 want = nearer ? ped : over(mini.at(i, j), ped);
          okVolume += maxAbs(g, want) <= 1.0;
        }
        if (thin.at(i, j).a > 0.0f) {
          ++overPanel;
          ASSERT_EQ(nearer != 0, p.tPedestal < p.tPanel);
          const glm::vec4 want = nearer ? ped : over(thin.at(i, j), ped);
          okPanel += maxAbs(g, want) <= 1.0;
        }
      }
    std::printf("  pedestal %s: over the volume %d/%d, over the panel %d/%d, top face %d/%d\n",
                nearer ? "nearer" : "farther", okVolume, overVolume, okPanel, overPanel, okTop,
                topFace);
    EXPECT_GT(overVolume, 20);
    EXPECT_GT(overPanel, 50);
    EXPECT_GT(topFace, 100);
    // Float (GPU) and double (CPU) slab tests may disagree on a pixel at a box's edge.
    EXPECT_GE(okVolume, int(0.97 * overVolume));
    EXPECT_GE(okPanel, int(0.97 * overPanel));
    EXPECT_GE(okTop, int(0.97 * topFace));
    const ImageDiff all = compareImages(got, cpuComposite(cam_, v, m, thin, mini));
    std::printf("  vs the CPU composite: rmse %.4f\n", all.rmse);
    EXPECT_LE(all.rmse, 1.0);
  }
}

TEST_F(MiniatureTest, OutlineDrawsTheBoxEdgesOnly) {
  Miniature m = miniature(beside());
  const ImageRGBA plain = withMiniature(m);
  m.outline = true;
  const ImageRGBA lined = withMiniature(m);
  int changed = 0, outline = 0;
  for (std::size_t k = 0; k < lined.pixels.size(); ++k) {
    if (lined.pixels[k] == plain.pixels[k]) continue;
    ++changed;
    outline += lined.pixels[k] == kMiniatureOutlineColor;
  }
  std::printf("  outline: %d pixels changed, %d of the outline colour\n", changed, outline);
  EXPECT_GT(outline, 40);
  EXPECT_EQ(changed, outline) << "only outline pixels change";
  EXPECT_LT(outline, int(0.1 * lined.pixels.size())) << "thin lines";
}

// A cropped miniature: the crop's box test (the volume box ∩ the crop box),
// its place in the depth order (the crop's entry, not the volume box's),
// the crop box's outline and the rectangle the classical pass writes.
TEST_F(MiniatureTest, CropBoxCutsOrdersAndOutlinesTheMiniature) {
  // No rotation: the volume's z is the world's, towards the eye. The box
  // straddles the panel's plane over the panel's lower edge on screen; the
  // crop keeps a part of the volume below the plane (farther than the
  // panel) while the volume box's own entry is above it (nearer).
  const Volume& v = ph_->volume;
  const glm::dvec3 a = v.indexToPhysical(glm::dvec3(0.0)),
                   b = v.indexToPhysical(glm::dvec3(v.dims() - 1));
  const glm::dvec3 lo = glm::min(a, b), hi = glm::max(a, b), e = hi - lo;
  Miniature m = miniature(placement(at(-0.8, -0.5, 0.0), 0.8 * h_, glm::dmat4(1.0)));
  const Miniature uncropped = m;
  m.params.crop = Box{{lo.x + 0.1 * e.x, lo.y + 0.15 * e.y, lo.z},
                      {lo.x + 0.8 * e.x, hi.y - 0.05 * e.y, lo.z + 0.4 * e.z}};
  const ImageRGBA thin = thinAlone(), mini = miniAlone(m), whole = miniAlone(uncropped);
  Frame f{FrameKind::Thin, {cam_}, thinParams_};
  f.miniature = m;
  FrameStats st;
  auto r = renderer_->renderViews(f, &st);
  ASSERT_TRUE(r.ok()) << r.error().message();
  const ImageRGBA got = (*r)[0];
  EXPECT_LT(countCovered(mini), countCovered(whole)) << "the crop cuts the classical view";

  // The depth order: where the panel and the cropped miniature overlap the
  // panel is in front, although the uncropped box is entered before it.
  int overlap = 0, boxInFront = 0, bad = 0;
  for (int j = 0; j < cam_.height; ++j)
    for (int i = 0; i < cam_.width; ++i) {
      const glm::vec4 t = thin.at(i, j), c = mini.at(i, j);
      if (t.a <= 0.0f || c.a <= 0.0f) continue;
      ++overlap;
      const PixelPieces p = pieces(cam_, i, j, v, m), q = pieces(cam_, i, j, v, uncropped);
      ASSERT_LT(p.tPanel, p.tBox) << "the crop lies below the panel's plane";
      boxInFront += q.tBox < q.tPanel;
      bad += maxAbs(got.at(i, j), over(t, c)) > 1.0;
    }
  std::printf(
      "  cropped: %d of %d pixels (uncropped %d), %d over the panel (%d with the box "
      "entered before it), %d off by > 1/255\n",
      countCovered(mini), int(mini.pixels.size()), countCovered(whole), overlap, boxInFront, bad);
  EXPECT_GE(overlap, 30);
  EXPECT_GT(boxInFront, int(0.9 * overlap));
  EXPECT_EQ(bad, 0);
  const ImageDiff all = compareImages(got, cpuComposite(cam_, v, m, thin, mini));
  std::printf("  cropped vs the CPU composite: rmse %.4f\n", all.rmse);
  EXPECT_LE(all.rmse, 1.0);

  // The rectangle: the bounds of the pixels whose rays meet box ∩ crop,
  // within the one pixel of margin (and one of rounding) of the projection.
  glm::ivec4 want(cam_.width, cam_.height, 0, 0);
  for (int j = 0; j < cam_.height; ++j)
    for (int i = 0; i < cam_.width; ++i)
      if (pieces(cam_, i, j, v, m).tBox < kFar || mini.at(i, j).a > 0.0f)
        want = glm::ivec4(std::min(want.x, i), std::min(want.y, j), std::max(want.z, i + 1),
                          std::max(want.w, j + 1));
  const glm::ivec4 area = st.miniatureArea;
  std::printf("  miniature area [%d, %d) x [%d, %d), the pixels hit [%d, %d) x [%d, %d)\n", area.x,
              area.z, area.y, area.w, want.x, want.z, want.y, want.w);
  EXPECT_LE(area.x, want.x);
  EXPECT_LE(area.y, want.y);
  EXPECT_GE(area.z, want.z);
  EXPECT_GE(area.w, want.w);
  EXPECT_LE(want.x - area.x, 3);
  EXPECT_LE(want.y - area.y, 3);
  EXPECT_LE(area.z - want.z, 3);
  EXPECT_LE(area.w - want.w, 3);

  // The outline frames the crop box: against the CPU's, away from the
  // threshold (float and double distances differ there).
  m.outline = true;
  const ImageRGBA lined = withMiniature(m), want2 = cpuComposite(cam_, v, m, thin, mini);
  int edge = 0, compared = 0, wrong = 0;
  double sum2 = 0.0;
  for (int j = 0; j < cam_.height; ++j)
    for (int i = 0; i < cam_.width; ++i) {
      const double px = pieces(cam_, i, j, v, m).outlinePx;
      if (std::abs(px - 0.75) < 0.2) continue;
      edge += px < 0.75;
      ++compared;
      const double d = maxAbs(lined.at(i, j), want2.at(i, j));
      sum2 += d * d;
      wrong += d > 1.0;
    }
  std::printf("  outline: %d pixels on the crop box's edges, %d of %d compared off by > 1/255\n",
              edge, wrong, compared);
  EXPECT_GT(edge, 40);
  EXPECT_GT(compared, int(0.9 * lined.pixels.size()));
  EXPECT_LE(std::sqrt(sum2 / compared), 1.0);
  EXPECT_LE(wrong, compared / 200);
}

TEST_F(MiniatureTest, StereoMultiviewEqualsSingleViews) {
  Miniature m = miniature(placement(at(-0.8, -0.8, 0.3), 0.8 * h_, tilt()));
  m.outline = true;
  m.pedestal = Box{ph_->volume.center() - glm::dvec3(40, 40, 80),
                   ph_->volume.center() + glm::dvec3(40, 40, -50)};
  const double ipd = 0.1 * glm::length(cam_.eye - cam_.target);
  const Camera eyes[2] = {cam_.shifted(-0.5 * ipd), cam_.shifted(0.5 * ipd)};
  for (bool multiview : {true, false}) {
    Frame f{FrameKind::Thin, {eyes[0], eyes[1]}, thinParams_, multiview};
    const std::vector<ImageRGBA> thinBoth = renderer_->renderViews(f).value();
    f.miniature = m;
    auto both = renderer_->renderViews(f);
    ASSERT_TRUE(both.ok()) << both.error().message();
    for (int e = 0; e < 2; ++e) {
      const ImageRGBA thinSingle = thinAlone(eyes[e]);
      Frame one{FrameKind::Thin, {eyes[e]}, thinParams_};
      one.miniature = m;
      const ImageRGBA single = render(one);
      // The thin pass alone is not always bit-identical under multiview
      // (lavapipe: a pixel on the image border, in the second view): the
      // miniature must add no difference of its own.
      int thinDiffers = 0, differs = 0;
      for (std::size_t k = 0; k < single.pixels.size(); ++k) {
        if (thinBoth[std::size_t(e)].pixels[k] != thinSingle.pixels[k]) {
          ++thinDiffers;
          continue;
        }
        differs += (*both)[std::size_t(e)].pixels[k] != single.pixels[k];
      }
      std::printf("  %s eye %d vs single view: %d pixels differ (the thin pass alone: %d)\n",
                  multiview ? "multiview" : "two-pass", e, differs, thinDiffers);
      EXPECT_EQ(differs, 0);
      EXPECT_LE(thinDiffers, 4);
      if (!multiview) {
        EXPECT_EQ(compareImages((*both)[std::size_t(e)], single).maxAbs, 0.0);
      }
      EXPECT_GT(compareImages(single, thinSingle).rmse, 1.0) << "the miniature is in view";
    }
    EXPECT_GT(compareImages((*both)[0], (*both)[1]).rmse, 1.0) << "the eyes differ";
  }
}

TEST_F(MiniatureTest, UnchangedFrameIsReusedAndAMovedMiniatureIsNot) {
  Frame f{FrameKind::Thin, {cam_}, thinParams_};
  f.miniature = miniature(beside());
  FrameStats st;
  ASSERT_TRUE(renderer_->renderViews(f, &st).ok());
  const std::uint64_t issued = renderer_->rendersIssued();
  const ImageRGBA first = *renderer_->readView(0);
  ASSERT_TRUE(renderer_->renderViews(f, &st).ok());
  EXPECT_TRUE(st.reused);
  EXPECT_EQ(renderer_->rendersIssued(), issued);
  f.miniature->worldFromVolume = glm::translate(glm::dmat4(1.0), glm::dvec3(0.1 * h_, 0.0, 0.0)) *
                                 f.miniature->worldFromVolume;
  ASSERT_TRUE(renderer_->renderViews(f, &st).ok());
  EXPECT_FALSE(st.reused);
  EXPECT_EQ(renderer_->rendersIssued(), issued + 1);
  EXPECT_GT(compareImages(*renderer_->readView(0), first).rmse, 1.0) << "it moved";
  // Dropping the miniature is a change too, and gives the thin view alone.
  f.miniature.reset();
  ASSERT_TRUE(renderer_->renderViews(f, &st).ok());
  EXPECT_FALSE(st.reused);
  EXPECT_EQ(compareImages(*renderer_->readView(0), thinAlone()).maxAbs, 0.0);
}

TEST_F(MiniatureTest, ClassicalFrameOrNonSimilarityIsBadInput) {
  Frame f{FrameKind::Classical, {test::classicalTestCamera(ph_->volume)}, params_};
  f.miniature = miniature(glm::dmat4(1.0));
  auto r = renderer_->renderFrame(f);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::BadInput);
  std::printf("  %s\n", r.error().message().c_str());
  Frame t{FrameKind::Thin, {cam_}, thinParams_};
  t.miniature = miniature(glm::scale(glm::dmat4(1.0), glm::dvec3(1.0, 2.0, 1.0)));
  r = renderer_->renderFrame(t);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::BadInput);
  t.miniature = miniature(glm::scale(glm::dmat4(1.0), glm::dvec3(1.0, 1.0, -1.0)));  // a mirror
  EXPECT_FALSE(renderer_->renderFrame(t).ok());
  t.miniature = miniature(glm::scale(glm::dmat4(1.0), glm::dvec3(0.5)));
  EXPECT_TRUE(renderer_->renderFrame(t).ok());
}

// Camera::transformed (the miniature's cameras): every pixel ray maps onto
// the transformed camera's, for random similarities, perspective (symmetric
// and asymmetric) and orthographic.
TEST(CameraTransformed, PixelRaysMapOntoTheTransformedCamerasRays) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    Camera c;
    c.width = 31;
    c.height = 17;
    c.eye = 50.0 * glm::dvec3(u(rng), u(rng), u(rng));
    c.target = c.eye + glm::dvec3(u(rng), u(rng), u(rng) + 2.5);
    c.up = glm::normalize(glm::dvec3(u(rng), 1.0, u(rng)));
    if (trial % 3 == 1) c.fov = FovAngles{-0.7, 0.4, 0.6, -0.5};
    if (trial % 3 == 2) {
      c.kind = Camera::Kind::Orthographic;
      c.orthoWidth = 30.0;
      c.orthoHeight = 20.0;
    }
    const double s = std::exp(2.0 * u(rng));
    const glm::dvec3 axis = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)) + 1e-3);
    const glm::dmat4 T =
        glm::translate(glm::dmat4(1.0), 100.0 * glm::dvec3(u(rng), u(rng), u(rng))) *
        glm::rotate(glm::dmat4(1.0), 3.0 * u(rng), axis) *
        glm::scale(glm::dmat4(1.0), glm::dvec3(s));
    ASSERT_TRUE(isSimilarity(T));
    // Products with inverses (as the XR app's T_flat_local x T_local_volume)
    // leave rounding in the last row: still a similarity.
    ASSERT_TRUE(isSimilarity(glm::inverse(glm::scale(T, glm::dvec3(1e3))) * T));
    const Camera t = c.transformed(T);
    for (int j = 0; j < c.height; j += 4)
      for (int i = 0; i < c.width; i += 5) {
        const Ray a = c.pixelRay(i, j), b = t.pixelRay(i, j);
        const glm::dvec3 d = glm::normalize(glm::dmat3(T) * a.direction);
        EXPECT_LT(glm::length(b.direction - d), 1e-9);
        // The origins lie on the same line (orthographic: the same point).
        const glm::dvec3 o(T * glm::dvec4(a.origin, 1.0));
        const glm::dvec3 off = b.origin - o;
        EXPECT_LT(glm::length(off - glm::dot(off, d) * d), 1e-9 * (1.0 + glm::length(o)));
      }
  }
}

}  // namespace
}  // namespace thinvol::gpu
