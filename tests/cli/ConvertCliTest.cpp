// thinvol convert, run as a user runs it: the store it writes is read back
// equal by zarr-python (v2) and by thinvol's reader (v3, sharded); an
// existing OUT, a bad IN and bad options are one error line with exit 2 and
// leave nothing behind; a folder of TIFF slices converts.
#include <gtest/gtest.h>

#include "CliTestUtil.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "scene/Volume.hpp"
#include "scene/VolumeIO.hpp"
#include "scene/VolumeSource.hpp"

namespace fs = std::filesystem;

namespace {

using thinvol::Volume;
using thinvol::VoxelType;
using thinvol::test::slurp;

// Empty for x < 8 (so some chunks are all fill), textured elsewhere.
Volume makeVolume(glm::ivec3 dims) {
  Volume v(dims, VoxelType::U16);
  v.setSpacing({0.5, 0.5, 1.5});
  v.setOrigin({1.0, 2.0, 3.0});
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 8; i < dims.x; ++i) v.setVoxel(i, j, k, (i * 131 + j * 17 + k * 1031) % 60000);
  return v;
}

class ConvertCli : public thinvol::test::CliFixture {
 protected:
  // Nothing but the expected entries in dir: no OUT.tmp-*, no OUT.old-*.
  void expectNoTemporaries() {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
      EXPECT_EQ(name.find(".old-"), std::string::npos) << name;
    }
  }

  // Level 0 of a v2 store through zarr-python, as raw little-endian bytes.
  std::string readWithZarrPython(const fs::path& store) {
    const std::string script = std::string(THINVOL_SOURCE_DIR) + "/tests/scene/zarr_read.py";
    const fs::path raw = dir / "level0.raw";
    const std::string cmd = "/usr/bin/python3 " + script + " " + store.string() + " 0 " +
                            raw.string() + " >" + (dir / "py.json").string() + " 2>" +
                            (dir / "py.err").string();
    EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(dir / "py.err");
    return slurp(raw);
  }

  static bool haveZarrPython() {
    return std::system("/usr/bin/python3 -c 'import zarr' >/dev/null 2>&1") == 0;
  }
};

std::string bytesOf(const Volume& v) {
  return std::string(reinterpret_cast<const char*>(v.bytes().data()), v.byteSize());
}

TEST_F(ConvertCli, NrrdToV2StoreThatZarrPythonReads) {
  if (!haveZarrPython()) GTEST_SKIP() << "/usr/bin/python3 with zarr is missing";
  const Volume v = makeVolume({45, 30, 21});
  ASSERT_TRUE(thinvol::saveVolume(v, dir / "v.nrrd", false).ok());
  const fs::path out = dir / "v.zarr";
  auto r = run({"convert", (dir / "v.nrrd").string(), "--out", out.string(), "--chunk", "16"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_EQ(r.out.rfind("convert: ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("3 levels"), std::string::npos) << r.out;  // 45 -> 23 -> 12 <= 16
  EXPECT_NE(r.out.find("skipped"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / ".zgroup"));
  EXPECT_TRUE(fs::exists(out / ".zattrs"));
  EXPECT_EQ(readWithZarrPython(out), bytesOf(v));
  expectNoTemporaries();
}

TEST_F(ConvertCli, ExistingOutIsRefusedUnlessForced) {
  const Volume v = makeVolume({20, 12, 9});
  ASSERT_TRUE(thinvol::saveVolume(v, dir / "v.nrrd").ok());
  const fs::path out = dir / "v.zarr";
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "old";
  auto r = run({"convert", (dir / "v.nrrd").string(), "--out", out.string()});
  thinvol::test::expectOneErrorLine(r, out.string(), "exists");
  EXPECT_TRUE(fs::exists(out / "keep.txt"));
  r = run({"convert", (dir / "v.nrrd").string(), "--out", out.string(), "--force", "--codec",
           "zstd", "--zarr", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "keep.txt"));
  EXPECT_TRUE(fs::exists(out / "zarr.json"));
  expectNoTemporaries();
}

TEST_F(ConvertCli, BadInputLeavesNothingBehind) {
  const fs::path bad = write("bad.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 10 10\n\n");
  const fs::path out = dir / "bad.zarr";
  auto r = run({"convert", bad.string(), "--out", out.string()});
  thinvol::test::expectOneErrorLine(r, "bad.nrrd", "");
  EXPECT_FALSE(fs::exists(out));
  r = run({"convert", (dir / "missing.nrrd").string(), "--out", out.string()});
  thinvol::test::expectOneErrorLine(r, "missing.nrrd", "");
  EXPECT_FALSE(fs::exists(out));
  expectNoTemporaries();
}

TEST_F(ConvertCli, BadOptionsAreOneLine) {
  const Volume v = makeVolume({20, 12, 9});
  ASSERT_TRUE(thinvol::saveVolume(v, dir / "v.nrrd").ok());
  const fs::path out = dir / "o.zarr";
  auto r = run({"convert", (dir / "v.nrrd").string(), "--out", out.string(), "--shards", "2"});
  thinvol::test::expectOneErrorLine(r, "--shards", "--zarr 3");
  r = run({"convert", (dir / "v.nrrd").string(), "--out", out.string(), "--codec", "lzma"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// Level 0 of a store through thinvol's reader, as bytes ("" on failure).
std::string level0Bytes(const fs::path& store) {
  auto src = thinvol::openVolumeSource(store.string());
  EXPECT_TRUE(src.ok()) << (src.ok() ? "" : src.error().message());
  if (!src.ok()) return "";
  auto got = (*src)->readLevel(0, std::uint64_t(1) << 30);
  EXPECT_TRUE(got.ok()) << (got.ok() ? "" : got.error().message());
  return got.ok() ? bytesOf(*got) : "";
}

TEST_F(ConvertCli, TiffStackFolderToShardedV3) {
  const Volume v = makeVolume({33, 26, 19});
  ASSERT_TRUE(thinvol::saveVolumeSlices(v, dir / "slices", thinvol::SliceFormat::Tiff).ok());
  const fs::path out = dir / "t.zarr";
  auto r = run({"convert", (dir / "slices").string(), "--out", out.string(), "--chunk", "8",
                "--zarr", "3", "--shards", "2", "--codec", "blosc-zstd"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("shards"), std::string::npos) << r.out;
  EXPECT_EQ(level0Bytes(out), bytesOf(v));
  if (haveZarrPython()) {
    const fs::path out2 = dir / "t2.zarr";
    r = run({"convert", (dir / "slices").string(), "--out", out2.string(), "--chunk", "8"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(readWithZarrPython(out2), bytesOf(v));
  }
  expectNoTemporaries();
}

// Slices larger than --max-memory allows: written in tiles, read back equal
// (by zarr-python too), the same files as the streaming order.
TEST_F(ConvertCli, TiffStackLargerThanTheMemoryBudgetIsWrittenInTiles) {
  const Volume v = makeVolume({45, 38, 21});
  ASSERT_TRUE(thinvol::saveVolumeSlices(v, dir / "slices", thinvol::SliceFormat::Tiff).ok());
  const fs::path tiled = dir / "tiled.zarr", whole = dir / "whole.zarr";
  auto r = run({"convert", (dir / "slices").string(), "--out", tiled.string(), "--chunk", "8",
                "--max-memory", "48K"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("written in tiles"), std::string::npos) << r.out;
  r = run({"convert", (dir / "slices").string(), "--out", whole.string(), "--chunk", "8"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("written in tiles"), std::string::npos) << r.out;
  EXPECT_EQ(level0Bytes(tiled), bytesOf(v));
  std::size_t compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(whole)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), whole);
    if (rel.filename() == ".zattrs") continue;  // names the store
    EXPECT_EQ(slurp(tiled / rel), slurp(e.path())) << rel;
    ++compared;
  }
  EXPECT_GT(compared, 20u);
  if (haveZarrPython()) {
    EXPECT_EQ(readWithZarrPython(tiled), bytesOf(v));
  }
  auto bad = run({"convert", (dir / "slices").string(), "--out", (dir / "b.zarr").string(),
                  "--max-memory", "lots"});
  thinvol::test::expectOneErrorLine(bad, "--max-memory", "not a size");
  expectNoTemporaries();
}

// docs/cli.md lists every option of convert (CliTest's check covers the others).
TEST_F(ConvertCli, DocsListEveryOption) {
  const std::string doc = slurp(fs::path(THINVOL_SOURCE_DIR) / "docs" / "cli.md");
  ASSERT_NE(doc.find("## `thinvol convert"), std::string::npos);
  const auto h = run({"convert", "--help"});
  ASSERT_EQ(h.code, 0);
  std::size_t pos = 0, options = 0;
  while ((pos = h.out.find("--", pos)) != std::string::npos) {
    const std::size_t end = h.out.find_first_of(" ,=\n", pos);
    const std::string opt = h.out.substr(pos, end - pos);
    pos = end;
    if (opt == "--help") continue;
    ++options;
    EXPECT_NE(doc.find("`" + opt), std::string::npos) << opt << " missing in docs/cli.md";
  }
  EXPECT_GE(options, 10u);
}

}  // namespace
