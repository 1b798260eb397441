// The thinvol binary as a user runs it: exit codes (0 ok, 2 bad input), one
// clear "error: <file>: <what>" line for each malformed-input class, and
// nothing written on failure.
#include <gtest/gtest.h>

#include "CliTestUtil.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "scene/Image.hpp"

namespace fs = std::filesystem;

namespace {

using thinvol::test::expectOneErrorLine;
using thinvol::test::RunResult;
using thinvol::test::slurp;

class Cli : public thinvol::test::CliFixture {
 protected:
  // A valid small scene on disk, from the built-in demo.
  void writeDemo() { ASSERT_EQ(run({"demo", "scroll", "--out", (dir / "demo").string()}).code, 0); }
};

TEST_F(Cli, HelpAndVersion) {
  RunResult h = run({"--help"});
  EXPECT_EQ(h.code, 0);
  for (const char* sub : {"render", "demo", "check", "apply", "flatten", "export", "bench"})
    EXPECT_NE(h.out.find(sub), std::string::npos);
  for (const char* sub : {"render", "demo", "check", "apply", "flatten", "export", "bench"}) {
    RunResult s = run({sub, "--help"});
    EXPECT_EQ(s.code, 0) << sub;
    EXPECT_NE(s.out.find("Usage"), std::string::npos) << sub;
  }
  RunResult v = run({"--version"});
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("thinvol "), std::string::npos);
}

TEST_F(Cli, UnknownOptionIsBadInput) {
  RunResult r = run({"render", "--no-such-option"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
}

TEST_F(Cli, UnknownDemo) {
  RunResult r = run({"render", "--demo", "teapot", "-o", (dir / "x.png").string()});
  expectOneErrorLine(r, "teapot", "unknown phantom");
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST_F(Cli, DemoWritesAllFilesAndCheckAcceptsThem) {
  writeDemo();
  for (const char* f : {"volume.nrrd", "curved.obj", "flat.obj", "truth.png", "meta.json"})
    EXPECT_TRUE(fs::exists(dir / "demo" / f)) << f;
  fs::path d = dir / "demo";
  RunResult c = run({"check", "--volume", (d / "volume.nrrd").string(), "--curved",
                     (d / "curved.obj").string(), "--flat", (d / "flat.obj").string()});
  EXPECT_EQ(c.code, 0) << c.err;
  for (const char* s : {"dimensions", "spacing", "origin", "value range", "vertices", "faces",
                        "boundary loops", "fallbacks", "inside"})
    EXPECT_NE(c.out.find(s), std::string::npos) << s << "\n" << c.out;
}

TEST_F(Cli, RenderFromFilesEqualsRenderFromDemo) {
  // The files `demo` writes hold the same scene as the built-in demo: the
  // renders agree (meshes pass through OBJ text, hence a tolerance).
  writeDemo();
  fs::path d = dir / "demo";
  RunResult a = run({"render", "--cpu", "--demo", "scroll", "--fit", "--size", "160", "-o",
                     (dir / "a.png").string()});
  ASSERT_EQ(a.code, 0) << a.err;
  nlohmann::json meta = nlohmann::json::parse(slurp(d / "meta.json"));
  auto num = [&](const char* k) { return std::to_string(meta.at(k).get<double>()); };
  RunResult b = run({"render",
                     "--cpu",
                     "--volume",
                     (d / "volume.nrrd").string(),
                     "--curved",
                     (d / "curved.obj").string(),
                     "--flat",
                     (d / "flat.obj").string(),
                     "--fit",
                     "--size",
                     "160",
                     "--front",
                     num("front"),
                     "--back",
                     num("back"),
                     "--tf-min",
                     num("tf_min"),
                     "--tf-max",
                     num("tf_max"),
                     "--iso",
                     num("iso"),
                     "--mode",
                     meta.at("mode").get<std::string>(),
                     "-o",
                     (dir / "b.png").string()});
  ASSERT_EQ(b.code, 0) << b.err;
  auto ia = thinvol::readPngRGBA(dir / "a.png"), ib = thinvol::readPngRGBA(dir / "b.png");
  ASSERT_TRUE(ia.ok() && ib.ok());
  ASSERT_EQ(ia->width, ib->width);
  ASSERT_EQ(ia->height, ib->height);
  EXPECT_LT(thinvol::compareImages(*ia, *ib).rmse, 1.0);
  // A negative length is rejected before anything is written.
  RunResult c =
      run({"render", "--demo", "scroll", "--front", "-1", "-o", (dir / "c.png").string()});
  EXPECT_EQ(c.code, 2);
  EXPECT_FALSE(fs::exists(dir / "c.png"));
}

TEST_F(Cli, MalformedVolumes) {
  writeDemo();
  fs::path d = dir / "demo";
  auto check = [&](const fs::path& vol) {
    return run({"check", "--volume", vol.string(), "--curved", (d / "curved.obj").string(),
                "--flat", (d / "flat.obj").string()});
  };
  expectOneErrorLine(check(write("empty.nrrd", "")), "empty.nrrd", "");
  std::mt19937 rng(5);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = char(rng() & 0xff);
  expectOneErrorLine(check(write("garbage.nrrd", garbage)), "garbage.nrrd", "");
  expectOneErrorLine(check(write("garbage.nii", garbage)), "garbage.nii", "");
  // A 93-byte header that declares 17 GB.
  std::string bomb =
      "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 2048 2048 2048\nencoding: gzip\n\n";
  expectOneErrorLine(check(write("bomb.nrrd", bomb + "xx")), "bomb.nrrd", "");
  expectOneErrorLine(
      check(write("trunc.nrrd",
                  "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw\n\n" +
                      std::string(100, 'a'))),
      "trunc.nrrd", "truncated");
  expectOneErrorLine(
      check(
          write("type.nrrd", "NRRD0004\ntype: foo\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n" +
                                 std::string(8, 'a'))),
      "type.nrrd", "");
  expectOneErrorLine(
      check(write("zero.nrrd",
                  "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 0 2\nencoding: raw\n\n")),
      "zero.nrrd", "");
  expectOneErrorLine(check(dir / "missing.nrrd"), "missing.nrrd", "");
}

TEST_F(Cli, MalformedMeshes) {
  writeDemo();
  fs::path d = dir / "demo";
  auto check = [&](const fs::path& curved, const fs::path& flat) {
    return run({"check", "--volume", (d / "volume.nrrd").string(), "--curved", curved.string(),
                "--flat", flat.string()});
  };
  fs::path flat = d / "flat.obj";
  expectOneErrorLine(check(write("empty.obj", ""), flat), "empty.obj", "");
  expectOneErrorLine(check(write("nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"), flat),
                     "nan.obj", "");
  expectOneErrorLine(check(write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"), flat),
                     "range.obj", "");
  // Vertex-count mismatch with the demo's flat mesh.
  expectOneErrorLine(check(write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), flat), "",
                     "vert");
  // A closed mesh (tetrahedron) for both.
  fs::path tet =
      write("tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
  expectOneErrorLine(check(tet, tet), "tet.obj", "");
  // Collinear flat mesh.
  fs::path c2 = write("c.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  fs::path col = write("col.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  expectOneErrorLine(check(c2, col), "col.obj", "");
}

// --context renders on the GPU by default (the CPU where there is no
// device, with a warning); the picture equals --cpu's within the renderer
// tests' bound (a few silhouette pixels may differ).
TEST_F(Cli, ContextRenderEqualsCpuReference) {
  fs::path gpu = dir / "context_gpu.png", cpu = dir / "context_cpu.png";
  RunResult r =
      run({"render", "--require-gpu", "--demo", "dome", "--context", "--size", "64x48", "-o",
           gpu.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(
      {"render", "--cpu", "--demo", "dome", "--context", "--size", "64x48", "-o", cpu.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  auto a = thinvol::readPngRGBA(gpu);
  auto b = thinvol::readPngRGBA(cpu);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LE(thinvol::compareImages(*a, *b).rmse, 2.0);
}

TEST_F(Cli, RenderWritesPng) {
  fs::path out = dir / "thin.png";
  RunResult r =
      run({"render", "--cpu", "--demo", "scroll", "--fit", "--size", "120", "-o", out.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));
  std::string png = slurp(out);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  fs::path ctx = dir / "context.png";
  r = run(
      {"render", "--cpu", "--demo", "scroll", "--context", "--size", "64x48", "-o", ctx.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(ctx));
  // Bad option values: exit 2, no file.
  fs::path bad = dir / "bad.png";
  EXPECT_EQ(run({"render", "--demo", "scroll", "--size", "0x5", "-o", bad.string()}).code, 2);
  EXPECT_EQ(run({"render", "--demo", "scroll", "--fit", "--context", "-o", bad.string()}).code, 2);
  EXPECT_EQ(
      run({"render", "--demo", "scroll", "--tf-min", "10", "--tf-max", "5", "-o", bad.string()})
          .code,
      2);
  EXPECT_FALSE(fs::exists(bad));
}

}  // namespace

namespace {

// docs/cli.md stays true to --help: every long option of every subcommand is on it.
TEST_F(Cli, DocsListEveryOption) {
  std::string doc = slurp(fs::path(THINVOL_SOURCE_DIR) / "docs" / "cli.md");
  ASSERT_FALSE(doc.empty());
  for (const char* sub :
       {"render", "demo", "check", "apply", "flatten", "export", "bench", "xr"}) {
    RunResult h = run({sub, "--help"});
    std::size_t pos = 0;
    while ((pos = h.out.find("--", pos)) != std::string::npos) {
      std::size_t end = h.out.find_first_of(" ,=\n", pos);
      std::string opt = h.out.substr(pos, end - pos);
      pos = end;
      if (opt == "--help") continue;
      EXPECT_NE(doc.find("`" + opt), std::string::npos)
          << sub << " " << opt << " missing in docs/cli.md";
    }
    EXPECT_NE(doc.find("## `thinvol " + std::string(sub)), std::string::npos) << sub;
  }
}

}  // namespace

namespace {

TEST_F(Cli, ConfigPresetsAndErrors) {
  // A preset from a user config file equals the same window given explicitly.
  fs::path cfg = write("my.toml", "[tf_presets.narrow]\ntf_min = 100.0\ntf_max = 140.0\n");
  fs::path a = dir / "a.png", b = dir / "b.png";
  RunResult ra = run({"render", "--demo", "scroll", "--fit", "--size", "96", "--config",
                      cfg.string(), "--tf-preset", "narrow", "-o", a.string()});
  ASSERT_EQ(ra.code, 0) << ra.err;
  RunResult rb = run({"render", "--demo", "scroll", "--fit", "--size", "96", "--tf-min", "100",
                      "--tf-max", "140", "-o", b.string()});
  ASSERT_EQ(rb.code, 0) << rb.err;
  EXPECT_EQ(slurp(a), slurp(b));
  // The shipped presets differ from it: the image changes.
  RunResult rc = run({"render", "--demo", "scroll", "--fit", "--size", "96", "--tf-preset", "sheet",
                      "-o", (dir / "c.png").string()});
  ASSERT_EQ(rc.code, 0) << rc.err;
  EXPECT_NE(slurp(a), slurp(dir / "c.png"));
  expectOneErrorLine(
      run({"render", "--demo", "scroll", "--tf-preset", "nope", "-o", (dir / "x.png").string()}),
      "--tf-preset", "unknown preset");
  expectOneErrorLine(
      run({"render", "--demo", "scroll", "--config", write("bad.toml", "[render\nx=").string(),
           "-o", (dir / "x.png").string()}),
      "bad.toml", "line");
  expectOneErrorLine(run({"render", "--demo", "scroll", "--config",
                          write("range.toml", "[render]\nstep_voxels = -1.0\n").string(), "-o",
                          (dir / "x.png").string()}),
                     "range.toml", "step_voxels");
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}

}  // namespace

// thinvol bench (brush timings included) is tested in tests/bench/.
