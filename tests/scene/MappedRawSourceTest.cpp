// Uncompressed NRRD and MetaImage read through a memory mapping
// (MappedRawSource.cpp): what ITK writes and what people write by hand gives
// loadVolume's geometry and voxels; malformed and hostile headers fail with
// one line, quickly, before anything is mapped.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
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

class MappedRawSourceTest : public test::TempDirTest {
 protected:
  MappedRawSourceTest() : TempDirTest("thinvol-rawsrc") {}
};

Volume makeVolume(glm::ivec3 dims, VoxelType type) {
  Volume v = test::patternVolume(dims, type);
  v.setSpacing({0.5, 0.75, 1.25});
  v.setOrigin({10.5, -3.25, 7.0});
  v.setDirection(glm::dmat3(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1)));
  v.updateStatistics();
  return v;
}

// The voxels of v as a file stores them: x fastest, in the given byte order.
std::string rawBytes(const Volume& v, bool bigEndian) {
  std::string s(reinterpret_cast<const char*>(v.bytes().data()), v.byteSize());
  std::size_t bpp = bytesPerVoxel(v.type());
  if (bigEndian)
    for (std::size_t i = 0; i < s.size(); i += bpp)
      std::reverse(s.begin() + long(i), s.begin() + long(i + bpp));
  return s;
}

Result<std::unique_ptr<VolumeSource>> open(const fs::path& p) {
  return source::openMappedRaw(p, SourceOptions{});
}

void expectSameAsLoadVolume(VolumeSource& src, const fs::path& p) {
  auto ref = loadVolume(p);
  ASSERT_TRUE(ref.ok()) << ref.error().message();
  const SourceLevel& l = src.level(0);
  ASSERT_TRUE(l.dims == ref->dims());
  ASSERT_EQ(src.type(), ref->type());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(l.spacing[i], ref->spacing()[i], 1e-12) << "axis " << i;
    EXPECT_NEAR(l.origin[i], ref->origin()[i], 1e-12) << "axis " << i;
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(l.direction[i][j], ref->direction()[i][j], 1e-12) << i << "," << j;
  }
  auto all = src.readLevel(0, 1u << 30);
  ASSERT_TRUE(all.ok()) << all.error().message();
  ASSERT_EQ(all->byteSize(), ref->byteSize());
  EXPECT_EQ(std::memcmp(all->bytes().data(), ref->bytes().data(), ref->byteSize()), 0);
  // One chunk directly, the last one (clipped at the volume's far corner).
  glm::ivec3 c = l.chunkCount() - 1;
  auto chunk = src.readChunks(0, {&c, 1});
  ASSERT_TRUE(chunk[0].ok() && chunk[0].value().has_value());
  glm::ivec3 lo = c * l.chunk;
  std::size_t bpp = bytesPerVoxel(src.type());
  EXPECT_EQ(std::memcmp(chunk[0].value()->data(),
                        ref->bytes().data() + ref->linearIndex(lo.x, lo.y, lo.z) * bpp,
                        std::size_t(std::min(l.chunk.x, l.dims.x - lo.x)) * bpp),
            0);
}

// Each named file in dir is a header the mapped source takes, and matches loadVolume.
void expectAllMatchLoadVolume(const fs::path& dir, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(source::looksLikeMappedRaw(dir / name));
    auto src = open(dir / name);
    ASSERT_TRUE(src.ok()) << src.error().message();
    expectSameAsLoadVolume(**src, dir / name);
  }
}

void expectOneLine(const Error& e) {
  EXPECT_FALSE(e.what.empty());
  EXPECT_EQ(e.message().find('\n'), std::string::npos) << e.message();
}

}  // namespace

TEST_F(MappedRawSourceTest, ItkWrittenNrrdAndMetaImageMatchLoadVolumeForEveryVoxelType) {
  for (VoxelType type : {VoxelType::U8, VoxelType::I16, VoxelType::U16, VoxelType::F32}) {
    for (const char* ext : {".nrrd", ".mha"}) {
      SCOPED_TRACE(std::string(toString(type)) + ext);
      Volume v = makeVolume({70, 33, 66}, type);
      fs::path raw = path(std::string("raw_") + std::string(toString(type)) + ext);
      fs::path packed = path(std::string("gz_") + std::string(toString(type)) + ext);
      ASSERT_TRUE(saveVolume(v, raw, /*compress=*/false).ok());
      ASSERT_TRUE(saveVolume(v, packed, /*compress=*/true).ok());
      EXPECT_TRUE(source::looksLikeMappedRaw(raw));
      EXPECT_FALSE(source::looksLikeMappedRaw(packed));  // compressed: ITK reads it whole
      auto src = open(raw);
      ASSERT_TRUE(src.ok()) << src.error().message();
      EXPECT_EQ((*src)->format(), "raw (mapped)");
      EXPECT_TRUE((*src)->level(0).chunk == glm::ivec3(64, 33, 64));
      expectSameAsLoadVolume(**src, raw);
    }
  }
}

TEST_F(MappedRawSourceTest, HandWrittenNrrdHeadersMatchLoadVolume) {
  Volume v = makeVolume({9, 7, 5}, VoxelType::I16);
  writeFile("be.raw", "two lines\nof text\n12345" + rawBytes(v, true));
  writeFile("le.raw", "trailing data is skipped by byte skip -1" + rawBytes(v, false));
  const std::string common = "type: short\ndimension: 3\nsizes: 9 7 5\nencoding: raw\n";
  const std::string dirs = "space directions: (0,1.5,0) (-2,0,0.5) (0.25,0,3)\n";
  writeFile("lps.nhdr", "NRRD0004\n# written by hand\n" + common + "endian: big\nspace: LPS\n" +
                            dirs + "space origin: (1,-2,3.5)\nkinds: domain domain domain\n" +
                            "line skip: 2\nbyte skip: 5\ndata file: be.raw\n");
  writeFile("ras.nhdr", "NRRD0005\n" + common + "endian: big\nspace: right-anterior-superior\n" +
                            dirs + "space origin: (1,-2,3.5)\nlineskip: 2\nbyteskip: 5\n" +
                            "datafile: ./be.raw\nmeta key:=ignored: value\n");
  writeFile("las.nhdr", "NRRD0004\n" + common + "endian: little\nspace: left-anterior-superior\n" +
                            dirs + "space origin: (4,5,6)\nbyte skip: -1\ndata file: le.raw\n");
  writeFile("spacings.nhdr", "NRRD0004\n" + common + "endian: little\nspacings: 0.5 nan 2\n" +
                                 "byte skip: -1\ndata file: le.raw\n");
  writeFile("attached.nrrd", "NRRD0004\n" + common + "endian: big\nspace: LPS\r\n" + dirs + "\n" +
                                 rawBytes(v, true));
  Volume flat = makeVolume({11, 6, 1}, VoxelType::F32);
  writeFile("flat.nrrd",
            "NRRD0004\ntype: float\ndimension: 2\nsizes: 11 6\nencoding: raw\n"
            "endian: little\nspace dimension: 2\nspace directions: (0,2) (3,0)\n"
            "space origin: (7,8)\n\n" +
                rawBytes(flat, false));
  expectAllMatchLoadVolume(
      dir_, {"lps.nhdr", "ras.nhdr", "las.nhdr", "spacings.nhdr", "attached.nrrd", "flat.nrrd"});
}

TEST_F(MappedRawSourceTest, HandWrittenMetaImageHeadersMatchLoadVolume) {
  Volume v = makeVolume({10, 6, 4}, VoxelType::U16);
  writeFile("data.raw", "abc" + rawBytes(v, true));
  const std::string geometry =
      "NDims = 3\nDimSize = 10 6 4\nElementSpacing = 0.5 2 1.5\nOffset = 1 2 -3\n"
      "TransformMatrix = 0 1 0 0 0 1 1 0 0\nElementType = MET_USHORT\n";
  writeFile("msb.mhd", "ObjectType = Image\n" + geometry +
                           "BinaryData = True\nBinaryDataByteOrderMSB = True\nHeaderSize = 3\n"
                           "ElementDataFile = data.raw\n");
  writeFile("local.mha",
            "NDims = 3\nDimSize = 10 6 4\nElementSize = 3 2 1\nPosition = 4 5 6\n"
            "ElementType = MET_USHORT\nElementByteOrderMSB = False\n"
            "ElementNumberOfChannels = 1\nCompressedData = False\n"
            "ElementDataFile = LOCAL\n" +
                rawBytes(v, false));
  Volume flat = makeVolume({5, 3, 1}, VoxelType::U8);
  writeFile("flat.mha",
            "NDims = 2\nDimSize = 5 3\nElementSpacing = 2 3\n"
            "TransformMatrix = 0 1 1 0\nElementType = MET_UCHAR\n"
            "ElementDataFile = LOCAL\n" +
                rawBytes(flat, false));
  expectAllMatchLoadVolume(dir_, {"msb.mhd", "local.mha", "flat.mha"});
}

TEST_F(MappedRawSourceTest, BadHeadersFailWithOneLineQuickly) {
  Volume v = makeVolume({20, 20, 20}, VoxelType::F32);
  ASSERT_TRUE(saveVolume(v, path("cut.nrrd"), false).ok());
  fs::resize_file(path("cut.nrrd"), fs::file_size(path("cut.nrrd")) - 100);
  const std::string nrrd = "NRRD0004\ntype: uchar\ndimension: 3\nencoding: raw\n";
  const std::string meta = "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n";
  const std::string eight(8, 'v');
  struct Case {
    std::string name, bytes, expect;
    ErrorCode code;
  } cases[] = {
      {"overflow.nrrd",
       "NRRD0004\ntype: float\ndimension: 3\nencoding: raw\nendian: little\n"
       "sizes: 2147483647 2147483647 2147483647\n\n" +
           eight,
       "overflows 64 bits", ErrorCode::BadInput},
      {"u64.nrrd", nrrd + "sizes: 99999999999999999999 1 1\n\n" + eight, "invalid NRRD sizes",
       ErrorCode::BadInput},
      {"int.nrrd", nrrd + "sizes: 4294967296 1 1\n\n" + eight, "too large", ErrorCode::BadInput},
      {"big.nrrd", nrrd + "sizes: 100 100 100\n\n" + eight, "truncated", ErrorCode::BadInput},
      {"nodata.nhdr", nrrd + "sizes: 2 2 2\n", "no blank line", ErrorCode::BadInput},
      {"gone.nhdr", nrrd + "sizes: 2 2 2\ndata file: gone.raw\n", "gone.raw", ErrorCode::Io},
      {"list.nhdr", nrrd + "sizes: 2 2 2\ndata file: LIST\na.raw\nb.raw\n", "several files",
       ErrorCode::Unsupported},
      {"gzip.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n" + eight,
       "not raw", ErrorCode::Unsupported},
      {"rgb.nrrd",
       nrrd + "sizes: 3 2 2\nkinds: RGB-color domain domain\n\n" + eight + eight + eight, "scalar",
       ErrorCode::Unsupported},
      {"double.nrrd",
       "NRRD0004\ntype: double\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n"
       "endian: little\n\n" +
           eight,
       "double", ErrorCode::Unsupported},
      {"long.nrrd", "NRRD0004\n" + std::string(2u << 20, '#') + "\n\n", "header longer",
       ErrorCode::BadInput},
      {"ndims.mha", "NDims = 99999999999\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
       "NDims 99999999999", ErrorCode::Unsupported},
      {"nofile.mha", meta + "BinaryData = True\n", "ElementDataFile", ErrorCode::BadInput},
      {"long.mha", "NDims = 3\nComment = " + std::string(2u << 20, 'x') + "\n", "header longer",
       ErrorCode::BadInput},
      {"pattern.mhd", meta + "ElementDataFile = slice%03d.raw 1 8 1\n", "several files",
       ErrorCode::Unsupported},
      {"zlib.mha", meta + "CompressedData = True\nElementDataFile = LOCAL\n" + eight, "compressed",
       ErrorCode::Unsupported},
      {"channels.mha", meta + "ElementNumberOfChannels = 3\nElementDataFile = LOCAL\n" + eight,
       "scalar", ErrorCode::Unsupported},
      {"double.mha",
       "NDims = 3\nDimSize = 1 1 1\nElementType = MET_DOUBLE\n"
       "ElementDataFile = LOCAL\n" +
           eight,
       "MET_DOUBLE", ErrorCode::Unsupported},
      {"short.mha", meta + "ElementDataFile = LOCAL\nabc", "truncated", ErrorCode::BadInput},
      {"binary.mha", std::string("\x89PNG\r\n\x1a\n", 8) + eight, "", ErrorCode::BadInput},
  };
  for (const Case& c : cases) writeFile(c.name, c.bytes);
  std::vector<Case> all(std::begin(cases), std::end(cases));
  all.push_back({"cut.nrrd", "", "truncated", ErrorCode::BadInput});
  // A FIFO as the data file must not block the open.
  ASSERT_EQ(::mkfifo(path("pipe.raw").c_str(), 0600), 0);
  writeFile("fifo.nhdr", nrrd + "sizes: 2 2 2\ndata file: pipe.raw\n");
  all.push_back({"fifo.nhdr", "", "not a file", ErrorCode::BadInput});
  for (const Case& c : all) {
    SCOPED_TRACE(c.name);
    auto t0 = Clock::now();
    auto src = open(path(c.name));
    EXPECT_LT(secondsSince(t0), 2.0);
    ASSERT_FALSE(src.ok()) << "accepted";
    expectOneLine(src.error());
    EXPECT_EQ(src.error().where, path(c.name).string());
    EXPECT_EQ(int(src.error().code), int(c.code)) << src.error().message();
    if (!c.expect.empty()) {
      EXPECT_NE(src.error().what.find(c.expect), std::string::npos) << src.error().what;
    }
    if (c.code == ErrorCode::Unsupported) {
      EXPECT_FALSE(source::looksLikeMappedRaw(path(c.name)));
    }
  }
  EXPECT_FALSE(source::looksLikeMappedRaw(writeFile("volume.nii", "NRRD0004\n")));
}

TEST_F(MappedRawSourceTest, DataFileShrinkingAfterOpenFailsReadsInsteadOfCrashing) {
  ASSERT_TRUE(saveVolume(makeVolume({40, 40, 40}, VoxelType::U8), path("v.nrrd"), false).ok());
  auto src = open(path("v.nrrd"));
  ASSERT_TRUE(src.ok()) << src.error().message();
  fs::resize_file(path("v.nrrd"), 100);
  glm::ivec3 c(0, 0, 0);
  auto r = (*src)->readChunks(0, {&c, 1});
  ASSERT_FALSE(r[0].ok());
  expectOneLine(r[0].error());
}

TEST_F(MappedRawSourceTest, OpensWithoutReadingTheVoxels) {
  Volume v = makeVolume({256, 256, 256}, VoxelType::U16);
  ASSERT_TRUE(saveVolume(v, path("big.nrrd"), false).ok());
  auto t0 = Clock::now();
  auto src = open(path("big.nrrd"));
  double openSeconds = secondsSince(t0);
  ASSERT_TRUE(src.ok()) << src.error().message();
  EXPECT_LT(openSeconds, 0.5);
  const SourceLevel& l = (*src)->level(0);
  glm::ivec3 n = l.chunkCount();
  t0 = Clock::now();
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x) {
        glm::ivec3 c(x, y, z);
        ASSERT_TRUE((*src)->readChunks(0, {&c, 1})[0].ok());
      }
  double perChunk = secondsSince(t0) / double(n.x * n.y * n.z);
  t0 = Clock::now();
  std::vector<std::byte> all(v.byteSize());  // readBox: readLevel adds statistics
  ASSERT_TRUE((*src)->readBox(0, glm::ivec3(0), l.dims, all).ok());
  double level = secondsSince(t0);
  EXPECT_EQ(std::memcmp(all.data(), v.bytes().data(), v.byteSize()), 0);
  t0 = Clock::now();
  ASSERT_TRUE(loadVolume(path("big.nrrd")).ok());
  double itk = secondsSince(t0);
  std::printf(
      "[ figures  ] 256^3 uint16 nrrd: open %.2f ms, chunk (%d,%d,%d) %.0f us, "
      "whole-volume readBox %.0f ms, loadVolume %.0f ms\n",
      openSeconds * 1e3, l.chunk.x, l.chunk.y, l.chunk.z, perChunk * 1e6, level * 1e3, itk * 1e3);
}
