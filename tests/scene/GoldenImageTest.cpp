// Golden images of the CPU reference: every phantom in every mode (thin view,
// --fit) and in the classical view. A failure writes the actual image and a
// diff into $THINVOL_TEST_OUTPUT_DIR; scripts/rebaseline_images.sh rewrites
// the expected images on purpose (THINVOL_REBASELINE=1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "TestPhantoms.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol {
namespace {

namespace fs = std::filesystem;

using test::cachedPhantom;
fs::path outputDir() {
  return test::testOutputDir();
}

void compareWithGolden(const ImageRGBA& actual, const std::string& name) {
  fs::path expectedPath = fs::path(THINVOL_EXPECTED_IMAGES_DIR) / (name + ".png");
  if (std::getenv("THINVOL_REBASELINE")) {
    ASSERT_TRUE(writePng(expectedPath, actual).ok());
    GTEST_SKIP() << "rebaselined " << expectedPath;
  }
  auto expected = readPngRGBA(expectedPath);
  ASSERT_TRUE(expected.ok()) << expected.error().message();
  // Compare what the file can hold: the actual image through the same PNG round trip.
  fs::path actualPath = outputDir() / (name + "_actual.png");
  ASSERT_TRUE(writePng(actualPath, actual).ok());
  ImageRGBA quantised = readPngRGBA(actualPath).value();
  ASSERT_EQ(quantised.width, expected->width);
  ASSERT_EQ(quantised.height, expected->height);
  ImageDiff d = compareImages(quantised, *expected);
  ::testing::Test::RecordProperty(name + "_rmse", std::to_string(d.rmse));
  if (d.rmse > 0.5 || d.maxAbs > 16.0) {
    ImageRGBA diff(actual.width, actual.height);
    for (std::size_t i = 0; i < diff.pixels.size(); ++i) {
      float e = glm::length(quantised.pixels[i] - expected->pixels[i]);
      diff.pixels[i] = glm::vec4(std::min(1.0f, 4.0f * e), 0, 0, 1);
    }
    (void)writePng(outputDir() / (name + "_diff.png"), diff);
    ADD_FAILURE() << name << ": rmse " << d.rmse << ", max " << d.maxAbs << " (8-bit units); see "
                  << actualPath;
  } else {
    fs::remove(actualPath);
  }
}

class GoldenImages : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenImages, ThinViewEveryMode) {
  const Phantom& ph = cachedPhantom(GetParam());
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  const int w = 160;
  Camera cam = Camera::fit(lo, hi, w, Camera::fitHeight(lo, hi, w));
  for (RenderMode m :
       {RenderMode::Dvr, RenderMode::Iso, RenderMode::IsoDistance, RenderMode::Mip}) {
    RenderParams p;
    p.mode = m;
    p.tfMin = ph.meta.tfMin;
    p.tfMax = ph.meta.tfMax;
    p.iso = ph.meta.iso;
    CpuRenderStats st;
    ImageRGBA img = renderThinCpu(ph.volume, shell, cam, p, {}, &st);
    EXPECT_EQ(st.nonFinite, 0u);
    compareWithGolden(img, GetParam() + "_" + std::string(toString(m)));
  }
}

TEST_P(GoldenImages, ClassicalView) {
  const Phantom& ph = cachedPhantom(GetParam());
  Shell shell = Shell::build(ph.mesh, ph.meta.front, ph.meta.back);
  const Volume& v = ph.volume;
  Camera cam = test::classicalTestCamera(v);
  RenderParams p;
  p.tfMin = ph.meta.tfMin;
  p.tfMax = ph.meta.tfMax;
  CpuRenderStats st;
  ImageRGBA img = renderClassicalCpu(v, &shell, cam, p, {}, &st);
  EXPECT_EQ(st.nonFinite, 0u);
  compareWithGolden(img, GetParam() + "_context");
}

INSTANTIATE_TEST_SUITE_P(Phantoms, GoldenImages,
                         ::testing::Values("scroll", "papyrus", "dome", "battery"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace thinvol
