// `--offset MM` as a user gives it: render's thin view with an offset d
// equals the lengths shifted by d (at normal incidence, --fit); export's
// layers span [offset - front, offset + back], so an offset export equals
// the shifted-lengths export file for file; a session refuses --offset as it
// refuses --front/--back (it holds them per vertex).
#include <gtest/gtest.h>

#include "CliTestUtil.hpp"
#include "scene/Image.hpp"

namespace fs = std::filesystem;

namespace {

class OffsetCli : public thinvol::test::CliFixture {};

TEST_F(OffsetCli, RenderAndExportSampleTheOffsetSlab) {
  const std::string a = (dir / "offset.png").string(), b = (dir / "shifted.png").string(),
                    z = (dir / "plain.png").string();
  const std::vector<std::string> base = {"render", "--demo", "papyrus", "--cpu", "--fit",
                                         "--size", "64"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> v = base;
    v.insert(v.end(), extra.begin(), extra.end());
    return v;
  };
  ASSERT_EQ(run(with({"--front", "1.2", "--back", "0.4", "--offset", "0.6", "-o", a})).code, 0);
  ASSERT_EQ(run(with({"--front", "0.6", "--back", "1.0", "-o", b})).code, 0);
  ASSERT_EQ(run(with({"--front", "1.2", "--back", "0.4", "-o", z})).code, 0);
  auto ia = thinvol::readPngRGBA(a), ib = thinvol::readPngRGBA(b), iz = thinvol::readPngRGBA(z);
  ASSERT_TRUE(ia.ok() && ib.ok() && iz.ok());
  EXPECT_LE(thinvol::compareImages(*ia, *ib).rmse, 0.5);
  EXPECT_GT(thinvol::compareImages(*ia, *iz).rmse, 1.0) << "the offset changed nothing";

  const std::vector<std::string> ex = {"export", "--demo", "scroll", "--layers", "3", "--size",
                                       "40"};
  auto exportTo = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> v = ex;
    v.insert(v.end(), extra.begin(), extra.end());
    v.insert(v.end(), {"--out", (dir / out).string()});
    return run(v);
  };
  ASSERT_EQ(exportTo("o", {"--front", "2", "--back", "0", "--offset", "1"}).code, 0);
  ASSERT_EQ(exportTo("s", {"--front", "1", "--back", "1"}).code, 0);
  for (const char* f : {"layers/00.tif", "layers/01.tif", "layers/02.tif", "mask.png"})
    EXPECT_EQ(thinvol::test::slurp(dir / "o" / f), thinvol::test::slurp(dir / "s" / f)) << f;

  // A session holds its offsets per vertex.
  const fs::path strokes = write("none.json", "[]");
  auto made = run({"apply", "--demo", "scroll", "--strokes", strokes.string(), "--out",
                   (dir / "session").string()});
  ASSERT_EQ(made.code, 0) << made.err;
  auto refused = run({"export", "--session", (dir / "session").string(), "--layers", "2",
                      "--offset", "1", "--out", (dir / "x").string()});
  thinvol::test::expectOneErrorLine(refused, "--session", "offset");
}

}  // namespace

namespace {

// --fit honours --up: 0,-1,0 is the default picture turned by 180 degrees
// pixel for pixel, 1,0,0 frames the turned extent (the picture's aspect
// turns with it), and an up along the view direction is one error line.
class FitUpCli : public thinvol::test::CliFixture {};

TEST_F(FitUpCli, FitTurnsThePictureToUp) {
  const std::vector<std::string> base = {"render", "--demo", "papyrus", "--cpu", "--fit",
                                         "--size", "64x40"};
  auto render = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> v = base;
    v.insert(v.end(), extra.begin(), extra.end());
    v.insert(v.end(), {"-o", (dir / out).string()});
    return run(v);
  };
  ASSERT_EQ(render("a.png", {}).code, 0);
  ASSERT_EQ(render("b.png", {"--up", "0,-1,0"}).code, 0);
  auto a = thinvol::readPngRGBA(dir / "a.png"), b = thinvol::readPngRGBA(dir / "b.png");
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->width, b->width);
  ASSERT_EQ(a->height, b->height);
  thinvol::ImageRGBA turned = *a;
  for (int y = 0; y < a->height; ++y)
    for (int x = 0; x < a->width; ++x) turned.at(x, y) = a->at(a->width - 1 - x, a->height - 1 - y);
  EXPECT_LE(thinvol::compareImages(turned, *b).rmse, 0.5);
  EXPECT_GT(thinvol::compareImages(*a, *b).rmse, 1.0) << "--up changed nothing";
  // Width only: the height follows the turned extent's aspect.
  const std::vector<std::string> w = {"render", "--demo", "papyrus", "--cpu", "--fit", "--size",
                                      "60"};
  auto wide = run({w[0], w[1], w[2], w[3], w[4], w[5], w[6], "-o", (dir / "c.png").string()});
  auto tall = run({w[0], w[1], w[2], w[3], w[4], w[5], w[6], "--up", "1,0,0", "-o",
                   (dir / "d.png").string()});
  ASSERT_EQ(wide.code, 0);
  ASSERT_EQ(tall.code, 0) << tall.err;
  auto c = thinvol::readPngRGBA(dir / "c.png"), d = thinvol::readPngRGBA(dir / "d.png");
  ASSERT_TRUE(c.ok() && d.ok());
  // (c's height is a rounded 12.4: 6 % of slack)
  EXPECT_NEAR((double(d->height) / 60.0) / (60.0 / double(c->height)), 1.0, 0.06)
      << c->height << " vs " << d->height;
  thinvol::test::expectOneErrorLine(render("e.png", {"--up", "0,0,1"}), "--up",
                                    "along --fit's view direction");
  // --annotate draws the labels and the bar over the same picture.
  ASSERT_EQ(render("f.png", {"--annotate"}).code, 0);
  auto f = thinvol::readPngRGBA(dir / "f.png");
  ASSERT_TRUE(f.ok());
  std::size_t changed = 0;
  for (std::size_t i = 0; i < f->pixels.size(); ++i) changed += f->pixels[i] != a->pixels[i];
  EXPECT_GT(changed, 20u);
  EXPECT_LT(changed, f->pixels.size() / 4);
  thinvol::test::expectOneErrorLine(
      run({"render", "--demo", "papyrus", "--context", "--annotate", "-o",
           (dir / "g.png").string()}),
      "--annotate", "drop --context");
}

}  // namespace
