// TIFF stacks read lazily (TiffStackSource.cpp): every layout loadVolume reads
// gives the same geometry and voxels through the source; layouts ITK cannot
// read (tiles) match the writer's own data; damaged and hostile files fail
// with one line, quickly, printing nothing; a chunk read touches one slice.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "../../scene/src/SourceFactories.hpp"
#include "TempDir.hpp"
#include "scene/Volume.hpp"
#include "scene/VolumeIO.hpp"
#include "scene/VolumeSource.hpp"

namespace fs = std::filesystem;
using namespace thinvol;
using Clock = std::chrono::steady_clock;

namespace {

using test::secondsSince;

class TiffStackSourceTest : public test::TempDirTest {
 protected:
  TiffStackSourceTest() : TempDirTest("thinvol-tiffsrc") {}
  // Runs a Python script with Debian's tifffile (not the pyenv python3).
  bool python(const std::string& script) const {
    writeFile("make.py", "import numpy as np, tifffile\nd = '" + dir_.string() + "/'\n" + script);
    return std::system(("/usr/bin/python3 " + path("make.py").string()).c_str()) == 0;
  }
  static bool haveTifffile() {
    static const bool ok =
        std::system("/usr/bin/python3 -c 'import numpy, tifffile' >/dev/null 2>&1") == 0;
    return ok;
  }
};

Volume makeVolume(glm::ivec3 dims, VoxelType type) {
  Volume v = test::patternVolume(dims, type);
  v.setSpacing({0.5, 0.3, 2.0});
  v.updateStatistics();
  return v;
}

Result<std::unique_ptr<VolumeSource>> open(const fs::path& p) {
  return source::openTiffStack(p, SourceOptions{});
}

// Geometry and voxels equal to loadVolume's, through readLevel and through
// single chunks read last to first (random access across pages or files).
void expectSameAsLoadVolume(VolumeSource& src, const fs::path& p) {
  auto ref = loadVolume(p);
  ASSERT_TRUE(ref.ok()) << ref.error().message();
  const SourceLevel& l = src.level(0);
  ASSERT_EQ(src.levelCount(), 1);
  ASSERT_TRUE(l.dims == ref->dims());
  ASSERT_EQ(src.type(), ref->type());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(l.spacing[i], ref->spacing()[i]) << "axis " << i;
    EXPECT_EQ(l.origin[i], ref->origin()[i]);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(l.direction[i][j], ref->direction()[i][j]);
  }
  auto all = src.readLevel(0, 1u << 30);
  ASSERT_TRUE(all.ok()) << all.error().message();
  ASSERT_EQ(all->byteSize(), ref->byteSize());
  EXPECT_EQ(std::memcmp(all->bytes().data(), ref->bytes().data(), ref->byteSize()), 0);
  const std::size_t bpp = bytesPerVoxel(src.type());
  glm::ivec3 n = l.chunkCount();
  for (int z = n.z - 1; z >= 0; --z)
    for (int y = n.y - 1; y >= 0; --y)
      for (int x = n.x - 1; x >= 0; --x) {
        glm::ivec3 c(x, y, z);
        auto r = src.readChunks(0, std::span<const glm::ivec3>(&c, 1));
        ASSERT_TRUE(r[0].ok()) << r[0].error().message();
        ASSERT_TRUE(r[0].value().has_value());
        const std::vector<std::byte>& chunk = *r[0].value();
        ASSERT_EQ(chunk.size(), l.chunkVoxels() * bpp);
        glm::ivec3 lo = c * l.chunk, hi = glm::min(lo + l.chunk, l.dims);
        for (int k = lo.z; k < hi.z; ++k)
          for (int j = lo.y; j < hi.y; ++j) {
            std::size_t at = ((std::size_t(k - lo.z) * l.chunk.y + (j - lo.y)) * l.chunk.x) * bpp;
            ASSERT_EQ(std::memcmp(chunk.data() + at,
                                  ref->bytes().data() + ref->linearIndex(lo.x, j, k) * bpp,
                                  std::size_t(hi.x - lo.x) * bpp),
                      0)
                << "chunk " << x << "," << y << "," << z << " row " << j;
          }
      }
}

// The writer's voxels (native little-endian raw) against the source's.
void expectSameAsRaw(VolumeSource& src, const fs::path& raw) {
  std::ifstream in(raw, std::ios::binary);
  std::string want((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto all = src.readLevel(0, 1u << 30);
  ASSERT_TRUE(all.ok()) << all.error().message();
  ASSERT_EQ(all->byteSize(), want.size());
  EXPECT_EQ(std::memcmp(all->bytes().data(), want.data(), want.size()), 0);
}

void expectOneLine(const Error& e) {
  EXPECT_FALSE(e.what.empty());
  EXPECT_EQ(e.message().find('\n'), std::string::npos) << e.message();
}

// A little-endian classic TIFF with one IFD; a StripOffsets value of 0 is
// replaced by the offset of `data`, which follows the IFD.
struct Tag {
  std::uint16_t tag, type;
  std::uint32_t count, value;
};
std::string tinyTiff(const std::vector<Tag>& tags, const std::string& data) {
  auto put = [](std::string& s, std::uint32_t v, int n) {
    for (int i = 0; i < n; ++i) s += char((v >> (8 * i)) & 0xff);
  };
  std::string s = "II*";
  s += '\0';
  put(s, 8, 4);
  put(s, std::uint32_t(tags.size()), 2);
  std::uint32_t dataAt = 8 + 2 + 12 * std::uint32_t(tags.size()) + 4;
  for (const Tag& t : tags) {
    put(s, t.tag, 2);
    put(s, t.type, 2);
    put(s, t.count, 4);
    put(s, t.tag == 273 && t.value == 0 ? dataAt : t.value, 4);
  }
  put(s, 0, 4);
  return s + data;
}
std::vector<Tag> greyTags(std::uint32_t w, std::uint32_t h, std::uint16_t bits, std::uint32_t rps,
                          std::uint32_t stripBytes, std::uint16_t spp = 1) {
  return {{256, 4, 1, w},
          {257, 4, 1, h},
          {258, 3, 1, bits},
          {259, 3, 1, 1},
          {262, 3, 1, spp == 1 ? 1u : 2u},
          {273, 4, 1, 0},
          {277, 3, 1, spp},
          {278, 4, 1, rps},
          {279, 4, 1, stripBytes}};
}

}  // namespace

TEST_F(TiffStackSourceTest, SliceFoldersMatchLoadVolumeForEveryVoxelType) {
  for (VoxelType type : {VoxelType::U8, VoxelType::I16, VoxelType::U16, VoxelType::F32}) {
    SCOPED_TRACE(std::string(toString(type)));
    fs::path folder = path(std::string("stack_") + std::string(toString(type)));
    ASSERT_TRUE(saveVolumeSlices(makeVolume({37, 23, 6}, type), folder, SliceFormat::Tiff).ok());
    EXPECT_TRUE(source::looksLikeTiffStack(folder));
    auto src = open(folder);
    ASSERT_TRUE(src.ok()) << src.error().message();
    EXPECT_EQ((*src)->format(), "tiff stack");
    expectSameAsLoadVolume(**src, folder);
  }
}

TEST_F(TiffStackSourceTest, MultiPageFilesMatchLoadVolume) {
  for (bool compress : {false, true}) {
    fs::path file = path(compress ? "deflate.tif" : "plain.tif");
    ASSERT_TRUE(saveVolume(makeVolume({45, 31, 7}, VoxelType::U16), file, compress).ok());
    EXPECT_TRUE(source::looksLikeTiffStack(file));
    auto src = open(file);
    ASSERT_TRUE(src.ok()) << src.error().message();
    EXPECT_EQ((*src)->format(), "multi-page tiff");
    expectSameAsLoadVolume(**src, file);
  }
  EXPECT_FALSE(source::looksLikeTiffStack(writeFile("fake.tif", "not a tiff")));
}

TEST_F(TiffStackSourceTest, TifffileStripsBigEndianBottomUpAndResolutionMatchLoadVolume) {
  if (!haveTifffile()) GTEST_SKIP() << "needs Debian's python3-tifffile (/usr/bin/python3)";
  ASSERT_TRUE(python(
      "a = (np.arange(5 * 40 * 37, dtype=np.uint32).reshape(5, 40, 37) * 2654435761 % 65521)\n"
      "kw = dict(photometric='minisblack', metadata=None)\n"
      "tifffile.imwrite(d + 'be.tif', a.astype(np.uint16), byteorder='>', rowsperstrip=3,\n"
      "                 resolution=(2.0, 4.0), resolutionunit='CENTIMETER', **kw)\n"
      "tifffile.imwrite(d + 'bef.tif', (a.astype(np.float32) - 999.5) / 7, byteorder='>',\n"
      "                 compression='zlib', rowsperstrip=7, **kw)\n"
      "tifffile.imwrite(d + 'one.tif', a[0].astype(np.int16) - 30000, rowsperstrip=8,\n"
      "                 resolution=(100.0, 50.0), resolutionunit='INCH', **kw)\n"
      "tifffile.imwrite(d + 'tall.tif', np.tile(a, (1, 5, 1))[:2].astype(np.uint16), "
      "rowsperstrip=3, **kw)\n"
      "tifffile.imwrite(d + 'bot.tif', a.astype(np.uint8), rowsperstrip=6,\n"
      "                 extratags=[(274, 'H', 1, 4, True)], **kw)\n"));
  for (const char* name : {"be.tif", "bef.tif", "one.tif", "tall.tif", "bot.tif"}) {
    SCOPED_TRACE(name);
    auto src = open(path(name));
    ASSERT_TRUE(src.ok()) << src.error().message();
    expectSameAsLoadVolume(**src, path(name));
  }
  auto be = open(path("be.tif"));
  ASSERT_TRUE(be.ok());
  EXPECT_DOUBLE_EQ((*be)->level(0).spacing.x, 5.0);  // 10 mm / 2 per cm
  EXPECT_DOUBLE_EQ((*be)->level(0).spacing.y, 2.5);
  // Strips of 3 rows are grouped into chunks of whole strips (here all 40 rows).
  EXPECT_TRUE((*be)->level(0).chunk == glm::ivec3(37, 40, 1));
  auto tall = open(path("tall.tif"));  // 200 rows: 22 strips of 3 make 66-row chunks
  ASSERT_TRUE(tall.ok());
  EXPECT_TRUE((*tall)->level(0).chunk == glm::ivec3(37, 66, 1));
}

TEST_F(TiffStackSourceTest, TifffileTilesMatchTheWrittenVoxels) {
  if (!haveTifffile()) GTEST_SKIP() << "needs Debian's python3-tifffile (/usr/bin/python3)";
  // ITK reads tiled TIFFs only as RGBA, so the writer's array is the reference.
  fs::create_directories(path("tstack"));
  ASSERT_TRUE(python(
      "a = (np.arange(4 * 50 * 70, dtype=np.uint32).reshape(4, 50, 70) * 2654435761 % 65521)\n"
      "kw = dict(photometric='minisblack', metadata=None, tile=(16, 32))\n"
      "b = a.astype(np.int16) - 20000\n"
      "tifffile.imwrite(d + 'tiles.tif', b, compression='zlib', **kw)\n"
      "b.astype('<i2').tofile(d + 'tiles.raw')\n"
      "f = (a.astype(np.float32) - 999.5) / 7\n"
      "tifffile.imwrite(d + 'ftiles.tif', f, byteorder='>', **kw)\n"
      "f.astype('<f4').tofile(d + 'ftiles.raw')\n"
      "for z in range(3):\n"
      "    tifffile.imwrite(d + 'tstack/s%d.tif' % (z * 5), a[z].astype(np.uint16), **kw)\n"
      "a[:3].astype('<u2').tofile(d + 'tstack.raw')\n"));
  for (const char* name : {"tiles", "ftiles", "tstack"}) {
    SCOPED_TRACE(name);
    auto src = open(path(name + std::string(name == std::string("tstack") ? "" : ".tif")));
    ASSERT_TRUE(src.ok()) << src.error().message();
    EXPECT_TRUE((*src)->level(0).chunk == glm::ivec3(32, 16, 1));
    expectSameAsRaw(**src, path(name + std::string(".raw")));
  }
}

TEST_F(TiffStackSourceTest, ChunkReadOpensOnlyItsSlice) {
  fs::path folder = path("lazy");
  Volume v = makeVolume({40, 30, 8}, VoxelType::U16);
  ASSERT_TRUE(saveVolumeSlices(v, folder, SliceFormat::Tiff).ok());
  auto src = open(folder);
  ASSERT_TRUE(src.ok()) << src.error().message();
  // Every other slice is now gone or empty; slice 3 alone must suffice.
  for (int z = 0; z < 8; ++z) {
    fs::path f = folder / ("slice_000" + std::to_string(z) + ".tif");
    if (z == 3) continue;
    if (z % 2)
      fs::remove(f);
    else
      fs::resize_file(f, 0);
  }
  const SourceLevel& l = (*src)->level(0);
  std::vector<std::byte> box(std::size_t(l.dims.x) * l.dims.y * 2);
  ASSERT_TRUE((*src)->readBox(0, {0, 0, 3}, {l.dims.x, l.dims.y, 4}, box).ok());
  EXPECT_EQ(std::memcmp(box.data(), v.bytes().data() + v.linearIndex(0, 0, 3) * 2, box.size()), 0);
  // A slice truncated after open fails on read, with one line.
  auto bad = (*src)->readBox(0, {0, 0, 4}, {l.dims.x, l.dims.y, 5}, box);
  ASSERT_FALSE(bad.ok());
  expectOneLine(bad.error());
  EXPECT_NE(bad.error().what.find("slice_0004.tif"), std::string::npos) << bad.error().what;
}

TEST_F(TiffStackSourceTest, FiveHundredTwelveSlicesOpenFastAndReadThroughFewHandles) {
  fs::path folder = path("big");
  Volume v = makeVolume({256, 256, 512}, VoxelType::U16);
  ASSERT_TRUE(saveVolumeSlices(v, folder, SliceFormat::Tiff).ok());
  auto t0 = Clock::now();
  auto src = open(folder);
  double openSeconds = secondsSince(t0);
  ASSERT_TRUE(src.ok()) << src.error().message();
  EXPECT_LT(openSeconds, 5.0);
  const SourceLevel& l = (*src)->level(0);
  glm::ivec3 n = l.chunkCount();
  std::vector<glm::ivec3> chunks;
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x) chunks.emplace_back(x, y, z);
  t0 = Clock::now();
  for (glm::ivec3 c : chunks) ASSERT_TRUE((*src)->readChunks(0, {&c, 1})[0].ok());
  double serial = secondsSince(t0);
  t0 = Clock::now();
  std::vector<std::byte> all(v.byteSize());  // readBox: readLevel adds statistics
  ASSERT_TRUE((*src)->readBox(0, glm::ivec3(0), l.dims, all).ok());
  double level = secondsSince(t0);
  EXPECT_EQ(std::memcmp(all.data(), v.bytes().data(), v.byteSize()), 0);
  t0 = Clock::now();
  ASSERT_TRUE(loadVolume(folder).ok());
  double itk = secondsSince(t0);
  std::printf(
      "[ figures  ] 512 slices 256x256 uint16: open %.1f ms, chunk (%d,%d,%d) %.1f us "
      "one at a time, whole-volume readBox %.0f ms, loadVolume %.0f ms\n",
      openSeconds * 1e3, l.chunk.x, l.chunk.y, l.chunk.z, serial / double(chunks.size()) * 1e6,
      level * 1e3, itk * 1e3);
}

TEST_F(TiffStackSourceTest, ConcurrentReadersInRandomOrderGetTheVoxels) {
  // 100 files (more than the 64 handles kept open) and a 100-page file (every
  // read jumps to another IFD), each read by 4 threads in their own order.
  Volume v = makeVolume({48, 40, 100}, VoxelType::I16);
  ASSERT_TRUE(saveVolumeSlices(v, path("many"), SliceFormat::Tiff).ok());
  ASSERT_TRUE(saveVolume(v, path("pages.tif"), true).ok());
  for (const char* name : {"many", "pages.tif"}) {
    SCOPED_TRACE(name);
    auto src = open(path(name));
    ASSERT_TRUE(src.ok()) << src.error().message();
    const SourceLevel& l = (*src)->level(0);
    std::vector<glm::ivec3> all;
    for (int z = 0; z < l.chunkCount().z; ++z)
      for (int y = 0; y < l.chunkCount().y; ++y) all.emplace_back(0, y, z);
    std::atomic<int> bad{0};
    auto reader = [&](unsigned seed) {
      std::vector<glm::ivec3> order = all;
      std::shuffle(order.begin(), order.end(), std::mt19937(seed));
      for (std::size_t i = 0; i < order.size(); i += 7) {
        std::span<const glm::ivec3> batch(order.data() + i,
                                          std::min<std::size_t>(7, order.size() - i));
        auto r = (*src)->readChunks(0, batch);
        for (std::size_t k = 0; k < batch.size(); ++k) {
          glm::ivec3 lo = batch[k] * l.chunk;
          int rows = std::min(l.chunk.y, l.dims.y - lo.y);
          if (!r[k].ok() ||
              std::memcmp(r[k].value()->data(), v.bytes().data() + v.linearIndex(0, lo.y, lo.z) * 2,
                          std::size_t(rows) * l.dims.x * 2) != 0)
            ++bad;
        }
      }
    };
    std::vector<std::thread> threads;
    for (unsigned t = 0; t < 4; ++t) threads.emplace_back(reader, t);
    for (std::thread& t : threads) t.join();
    EXPECT_EQ(bad.load(), 0);
  }
}

TEST_F(TiffStackSourceTest, MismatchedSlicesNameTheFirstOddFile) {
  fs::path folder = path("mixed");
  ASSERT_TRUE(
      saveVolumeSlices(makeVolume({20, 10, 3}, VoxelType::U8), folder, SliceFormat::Tiff).ok());
  ASSERT_TRUE(saveVolume(makeVolume({20, 11, 1}, VoxelType::U8), folder / "slice_0010.tif").ok());
  ASSERT_TRUE(saveVolume(makeVolume({20, 10, 1}, VoxelType::U16), folder / "slice_0011.tif").ok());
  auto src = open(folder);
  ASSERT_FALSE(src.ok());
  expectOneLine(src.error());
  EXPECT_NE(src.error().what.find("slice_0010.tif"), std::string::npos) << src.error().what;
}

TEST_F(TiffStackSourceTest, HostileFilesFailWithOneLineQuicklyAndSilently) {
  // A 3-page file whose last IFD points back to the first.
  fs::path loop = path("loop.tif");
  ASSERT_TRUE(saveVolume(makeVolume({16, 8, 3}, VoxelType::U8), loop, false).ok());
  {
    std::fstream f(loop, std::ios::in | std::ios::out | std::ios::binary);
    auto u32 = [&](std::uint64_t at) {
      unsigned char b[4];
      f.seekg(std::streamoff(at));
      f.read(reinterpret_cast<char*>(b), 4);
      return std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 |
             std::uint32_t(b[3]) << 24;
    };
    ASSERT_EQ(u32(0) & 0xffff, 0x4949u);  // "II"
    std::uint32_t first = u32(4), ifd = first, nextAt = 0;
    for (int i = 0; i < 3; ++i) {
      f.seekg(ifd);
      unsigned char c[2];
      f.read(reinterpret_cast<char*>(c), 2);
      nextAt = ifd + 2 + 12 * (std::uint32_t(c[0]) | std::uint32_t(c[1]) << 8);
      ifd = u32(nextAt);
    }
    ASSERT_EQ(ifd, 0u);
    unsigned char b[4] = {std::uint8_t(first), std::uint8_t(first >> 8), std::uint8_t(first >> 16),
                          std::uint8_t(first >> 24)};
    f.seekp(nextAt);
    f.write(reinterpret_cast<char*>(b), 4);
  }
  // Truncated: the IFD is at the end of ITK's files, so half a file has none.
  fs::path cut = path("cut.tif");
  ASSERT_TRUE(saveVolume(makeVolume({64, 64, 1}, VoxelType::U16), cut, false).ok());
  fs::resize_file(cut, fs::file_size(cut) / 2);
  std::string strip(64, '\0');
  struct Case {
    std::string name, bytes, expect;
    ErrorCode code;
  } cases[] = {
      {"huge.tif", tinyTiff(greyTags(2147483647, 2147483647, 16, 1, 64), strip), "",
       ErrorCode::BadInput},
      {"wide.tif", tinyTiff(greyTags(0xffffffffu, 2, 8, 1, 64), strip), "", ErrorCode::BadInput},
      {"tall.tif", tinyTiff(greyTags(16, 2000000000, 8, 1, 16), strip), "", ErrorCode::BadInput},
      {"rgb.tif", tinyTiff(greyTags(4, 4, 8, 4, 48, 3), strip), "3 samples per pixel",
       ErrorCode::Unsupported},
      {"odd.tif", tinyTiff(greyTags(4, 4, 12, 4, 24), strip), "12-bit", ErrorCode::Unsupported},
      {"short.tif", tinyTiff(greyTags(8, 8, 8, 8, 64), std::string(10, 'x')), "",
       ErrorCode::BadInput},
      {"garbage.tif", std::string("II*\0\x08\0\0\0\xff\xff", 10) + std::string(100, '\xee'), "",
       ErrorCode::BadInput},
  };
  for (const Case& c : cases) writeFile(c.name, c.bytes);
  std::vector<std::pair<std::string, std::string>> all = {{"loop.tif", "loop"}, {"cut.tif", ""}};
  for (const Case& c : cases) all.emplace_back(c.name, c.expect);
  ::testing::internal::CaptureStderr();
  for (const auto& [name, expect] : all) {
    SCOPED_TRACE(name);
    auto t0 = Clock::now();
    auto src = open(path(name));
    Result<void> read;
    if (src.ok()) {  // some damage only shows when the voxels are read
      const SourceLevel& l = (*src)->level(0);
      std::vector<std::byte> box(std::size_t(l.chunk.x) * l.chunk.y *
                                 bytesPerVoxel((*src)->type()));
      read = (*src)->readBox(0, {0, 0, 0}, glm::min(l.chunk, l.dims), box);
    }
    EXPECT_LT(secondsSince(t0), 3.0);
    ASSERT_FALSE(src.ok() && read.ok()) << "accepted";
    const Error& e = src.ok() ? read.error() : src.error();
    expectOneLine(e);
    EXPECT_EQ(e.where, path(name).string());
    if (!expect.empty()) {
      EXPECT_NE(e.what.find(expect), std::string::npos) << e.what;
    }
    for (const Case& c : cases) {
      if (c.name == name) {
        EXPECT_EQ(int(e.code), int(c.code)) << e.message();
      }
    }
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}
