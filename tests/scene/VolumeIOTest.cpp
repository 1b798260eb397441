// Volume I/O: round trips through every format, and one test per class of
// malformed input (each must fail cleanly, naming the file and the reason,
// before anything large is allocated).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "TempDir.hpp"
#include "scene/Volume.hpp"
#include "scene/VolumeIO.hpp"

namespace fs = std::filesystem;
using thinvol::ErrorCode;
using thinvol::Volume;
using thinvol::VoxelType;

namespace {

class VolumeIOTest : public thinvol::test::TempDirTest {
 protected:
  VolumeIOTest() : TempDirTest("thinvol-volio") {}
};

// A volume whose every voxel differs from its neighbours, covering negative
// values for int16 and fractions for float32.
Volume makeVolume(glm::ivec3 dims, VoxelType type) {
  Volume v(dims, type);
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        double x = double((i * 7 + j * 13 + k * 29) % 251);
        switch (type) {
          case VoxelType::U8:
            break;
          case VoxelType::I16:
            x = x * 100 - 12000;
            break;
          case VoxelType::U16:
            x = x * 250 + 3;
            break;
          case VoxelType::F32:
            x = x * 0.25 - 20.125;
            break;
        }
        v.setVoxel(i, j, k, x);
      }
  v.setSpacing({0.5, 0.75, 1.25});
  v.setOrigin({10.5, -3.25, 7.0});
  // A rotation by 90 degrees about z: exact in every format's number syntax.
  v.setDirection(glm::dmat3(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1)));
  v.updateStatistics();
  return v;
}

void expectSameVoxels(const Volume& expected, const Volume& actual) {
  ASSERT_EQ(expected.dims(), actual.dims());
  ASSERT_EQ(expected.type(), actual.type()) << thinvol::toString(actual.type());
  ASSERT_EQ(expected.byteSize(), actual.byteSize());
  EXPECT_EQ(0, std::memcmp(expected.bytes().data(), actual.bytes().data(), expected.byteSize()));
}

void expectNear(glm::dvec3 a, glm::dvec3 b, double tol, const char* what) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tol) << what << "[" << i << "]";
}

void expectSameSpace(const Volume& expected, const Volume& actual, double tol) {
  expectNear(expected.spacing(), actual.spacing(), tol, "spacing");
  expectNear(expected.origin(), actual.origin(), tol, "origin");
  for (int c = 0; c < 3; ++c)
    expectNear(expected.direction()[c], actual.direction()[c], tol, "direction");
}

Volume roundTrip(const Volume& v, const fs::path& p, bool compress) {
  auto saved = thinvol::saveVolume(v, p, compress);
  EXPECT_TRUE(saved.ok()) << (saved.ok() ? "" : saved.error().message());
  auto loaded = thinvol::loadVolume(p);
  EXPECT_TRUE(loaded.ok()) << (loaded.ok() ? "" : loaded.error().message());
  return loaded.ok() ? std::move(loaded).value() : Volume();
}

// The failure contract: not ok, the expected code, the path in where, and a
// specific phrase in the one-line message.
void expectFailure(const thinvol::Result<Volume>& r, ErrorCode code, const fs::path& p,
                   const std::string& phrase) {
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(int(code), int(r.error().code)) << r.error().message();
  EXPECT_EQ(p.string(), r.error().where);
  EXPECT_NE(std::string::npos, r.error().what.find(phrase)) << r.error().message();
  EXPECT_EQ(std::string::npos, r.error().what.find('\n')) << r.error().message();
}

std::string nrrdHeader(const std::string& type, const std::string& sizes,
                       const std::string& encoding, const std::string& extra = "") {
  return "NRRD0004\ntype: " + type + "\ndimension: 3\nsizes: " + sizes + "\nencoding: " + encoding +
         "\nendian: little\n" + extra + "\n";
}

}  // namespace

// ---------------------------------------------------------------- round trips

TEST_F(VolumeIOTest, NrrdRawRoundTrip) {
  Volume v = makeVolume({12, 9, 7}, VoxelType::I16);
  Volume r = roundTrip(v, path("v.nrrd"), false);
  expectSameVoxels(v, r);
  expectSameSpace(v, r, 1e-12);
  EXPECT_EQ(v.valueRange(), r.valueRange());  // statistics are ready after loading
}

TEST_F(VolumeIOTest, NrrdGzipRoundTripWithObliqueDirection) {
  Volume v = makeVolume({16, 8, 5}, VoxelType::F32);
  glm::dvec3 a = glm::normalize(glm::dvec3(1, 2, 2)), b = glm::normalize(glm::cross(a, {0, 0, 1}));
  v.setDirection(glm::dmat3(a, b, glm::cross(a, b)));
  Volume r = roundTrip(v, path("v.nrrd"), true);
  expectSameVoxels(v, r);
  expectSameSpace(v, r, 1e-9);
  // gzip made the file smaller than the voxels.
  EXPECT_LT(fs::file_size(path("v.nrrd")), v.byteSize());
}

TEST_F(VolumeIOTest, NiftiRoundTrip) {
  Volume v = makeVolume({10, 11, 6}, VoxelType::U16);
  Volume r = roundTrip(v, path("v.nii"), true);
  expectSameVoxels(v, r);
  expectSameSpace(v, r, 1e-5);  // NIfTI stores float32 geometry
}

TEST_F(VolumeIOTest, NiftiGzRoundTrip) {
  Volume v = makeVolume({10, 11, 6}, VoxelType::I16);
  Volume r = roundTrip(v, path("v.nii.gz"), true);
  expectSameVoxels(v, r);
  expectSameSpace(v, r, 1e-5);
}

TEST_F(VolumeIOTest, MetaImageRoundTrip) {
  Volume v = makeVolume({9, 7, 5}, VoxelType::U8);
  Volume r = roundTrip(v, path("v.mha"), false);
  expectSameVoxels(v, r);
  expectSameSpace(v, r, 1e-9);
  Volume f = makeVolume({9, 7, 5}, VoxelType::F32);
  Volume rf = roundTrip(f, path("f.mha"), true);
  expectSameVoxels(f, rf);
  expectSameSpace(f, rf, 1e-9);
}

TEST_F(VolumeIOTest, MultiPageTiffRoundTrip) {
  for (VoxelType type : {VoxelType::U8, VoxelType::U16, VoxelType::I16, VoxelType::F32}) {
    SCOPED_TRACE(std::string(thinvol::toString(type)));
    Volume v = makeVolume({13, 10, 4}, type);
    Volume r = roundTrip(v, path(std::string("v_") + std::string(thinvol::toString(type)) + ".tif"),
                         type == VoxelType::U16);
    expectSameVoxels(v, r);  // TIFF keeps no origin or direction
  }
}

TEST_F(VolumeIOTest, TiffFolderSortedByNumber) {
  // Slices named 1, 2, ..., 10: a plain string sort would put 10 second.
  Volume v = makeVolume({8, 6, 10}, VoxelType::U8);
  fs::create_directories(path("stack"));
  for (int z = 0; z < 10; ++z) {
    Volume s({8, 6, 1}, VoxelType::U8);
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 8; ++i) s.setVoxel(i, j, 0, v.voxel(i, j, z));
    auto saved =
        thinvol::saveVolume(s, path("stack") / ("img" + std::to_string(z + 1) + ".tif"), false);
    ASSERT_TRUE(saved.ok()) << saved.error().message();
  }
  auto r = thinvol::loadVolume(path("stack"));
  ASSERT_TRUE(r.ok()) << r.error().message();
  expectSameVoxels(v, *r);
}

TEST_F(VolumeIOTest, TiffFolderFromSaveVolumeSlices) {
  Volume v = makeVolume({7, 5, 6}, VoxelType::U16);
  ASSERT_TRUE(thinvol::saveVolumeSlices(v, path("slices"), thinvol::SliceFormat::Tiff).ok());
  EXPECT_TRUE(fs::exists(path("slices") / "slice_0000.tif"));
  auto r = thinvol::loadVolume(path("slices"));
  ASSERT_TRUE(r.ok()) << r.error().message();
  expectSameVoxels(v, *r);
}

TEST_F(VolumeIOTest, DicomSeriesRoundTrip) {
  Volume v = makeVolume({12, 10, 6}, VoxelType::I16);
  auto saved = thinvol::saveVolumeSlices(v, path("dicom"), thinvol::SliceFormat::Dicom);
  ASSERT_TRUE(saved.ok()) << saved.error().message();
  EXPECT_TRUE(fs::exists(path("dicom") / "slice_0005.dcm"));
  auto r = thinvol::loadVolume(path("dicom"));
  ASSERT_TRUE(r.ok()) << r.error().message();
  expectSameVoxels(v, *r);
  // DICOM keeps position, orientation and in-plane spacing as decimal
  // strings; the slice spacing comes from the positions.
  expectSameSpace(v, *r, 1e-6);
}

TEST_F(VolumeIOTest, DicomSeriesUnsignedAndByte) {
  for (VoxelType type : {VoxelType::U8, VoxelType::U16}) {
    SCOPED_TRACE(std::string(thinvol::toString(type)));
    Volume v = makeVolume({6, 5, 4}, type);
    fs::path folder = path(std::string("dicom_") + std::string(thinvol::toString(type)));
    ASSERT_TRUE(thinvol::saveVolumeSlices(v, folder, thinvol::SliceFormat::Dicom).ok());
    auto r = thinvol::loadVolume(folder);
    ASSERT_TRUE(r.ok()) << r.error().message();
    expectSameVoxels(v, *r);
  }
}

TEST_F(VolumeIOTest, DicomRefusesFloat) {
  Volume v = makeVolume({4, 4, 2}, VoxelType::F32);
  auto r = thinvol::saveVolumeSlices(v, path("dicom"), thinvol::SliceFormat::Dicom);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(int(ErrorCode::Unsupported), int(r.error().code));
}

TEST_F(VolumeIOTest, RawBigEndianWithHeader) {
  Volume v = makeVolume({5, 4, 3}, VoxelType::U16);
  std::string bytes(16, 'H');  // a header to skip
  for (std::size_t i = 0; i < v.voxelCount(); ++i) {
    std::uint16_t x;
    std::memcpy(&x, v.bytes().data() + 2 * i, 2);
    bytes += char(x >> 8);
    bytes += char(x & 0xff);
  }
  fs::path p = writeFile("v.raw", bytes);
  thinvol::VolumeLoadOptions options;
  options.raw =
      thinvol::RawVolumeSpec{{5, 4, 3}, VoxelType::U16, {0.5, 0.75, 1.25}, {1, 2, 3}, true, 16};
  auto r = thinvol::loadVolume(p, options);
  ASSERT_TRUE(r.ok()) << r.error().message();
  expectSameVoxels(v, *r);
  expectNear(r->spacing(), {0.5, 0.75, 1.25}, 0, "spacing");
  expectNear(r->origin(), {1, 2, 3}, 0, "origin");
}

TEST_F(VolumeIOTest, RawTruncated) {
  fs::path p = writeFile("v.raw", std::string(100, '\0'));
  thinvol::VolumeLoadOptions options;
  options.raw = thinvol::RawVolumeSpec{{8, 8, 8}, VoxelType::U8, {1, 1, 1}, {0, 0, 0}, false, 0};
  expectFailure(thinvol::loadVolume(p, options), ErrorCode::BadInput, p, "truncated");
  options.raw->dims = {0, 8, 8};
  expectFailure(thinvol::loadVolume(p, options), ErrorCode::BadInput, p, "dimensions");
}

TEST_F(VolumeIOTest, HandWrittenNrrdHeaderWithAttachedData) {
  std::string body;
  for (int i = 0; i < 2 * 3 * 2; ++i) body += char(i * 10);
  fs::path p =
      writeFile("h.nrrd", nrrdHeader("uchar", "2 3 2", "raw", "spacings: 0.5 2 3\n") + body);
  auto r = thinvol::loadVolume(p);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(glm::ivec3(2, 3, 2), r->dims());
  EXPECT_EQ(VoxelType::U8, r->type());
  EXPECT_EQ(110.0, r->voxel(1, 2, 1));
  expectNear(r->spacing(), {0.5, 2, 3}, 0, "spacing");
}

TEST_F(VolumeIOTest, DetachedNrrdHeader) {
  writeFile("d.raw", std::string(4 * 4 * 4 * 2, '\x01'));
  fs::path p = writeFile("d.nhdr", nrrdHeader("short", "4 4 4", "raw", "data file: d.raw\n"));
  auto r = thinvol::loadVolume(p);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(VoxelType::I16, r->type());
  EXPECT_EQ(257.0, r->voxel(3, 3, 3));
  // The data file shrinks: the header now promises more than it holds.
  writeFile("d.raw", std::string(100, '\x01'));
  expectFailure(thinvol::loadVolume(p), ErrorCode::BadInput, p, "truncated");
  fs::remove(path("d.raw"));
  expectFailure(thinvol::loadVolume(p), ErrorCode::BadInput, p, "d.raw");
}

TEST_F(VolumeIOTest, MetaImageDetachedAndSizeClaims) {
  std::string header =
      "ObjectType = Image\nNDims = 3\nDimSize = 4 4 2\nElementSpacing = 0.5 1 2\n"
      "ElementType = MET_USHORT\nElementByteOrderMSB = False\n";
  writeFile("m.raw", std::string(4 * 4 * 2 * 2, '\x02'));
  fs::path p = writeFile("m.mhd", header + "ElementDataFile = m.raw\n");
  auto r = thinvol::loadVolume(p);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(VoxelType::U16, r->type());
  EXPECT_EQ(514.0, r->voxel(3, 3, 1));
  expectNear(r->spacing(), {0.5, 1, 2}, 0, "spacing");
  writeFile("m.raw", std::string(10, '\x02'));
  expectFailure(thinvol::loadVolume(p), ErrorCode::BadInput, p,
                "truncated: header declares 64 bytes");
  // A compressed stream that claims more bytes than the file has: MetaIO
  // would allocate the claim.
  fs::path c = writeFile("c.mha", header +
                                      "CompressedData = True\nCompressedDataSize = 99999999999\n"
                                      "ElementDataFile = LOCAL\n" +
                                      std::string(64, 'x'));
  expectFailure(thinvol::loadVolume(c), ErrorCode::BadInput, c,
                "truncated: header declares 99999999999 bytes of compressed data");
  // A compression bomb.
  std::string bomb =
      "ObjectType = Image\nNDims = 3\nDimSize = 2048 2048 2048\n"
      "ElementType = MET_USHORT\nCompressedData = True\nElementDataFile = LOCAL\n";
  fs::path b = writeFile("b.mha", bomb + std::string(64, 'x'));
  thinvol::VolumeLoadOptions options;
  options.maxMemoryBytes = std::uint64_t(1) << 62;
  expectFailure(thinvol::loadVolume(b, options), ErrorCode::BadInput, b,
                "compressed data has only");
}

TEST_F(VolumeIOTest, TypesAreWidenedOrConverted) {
  // int8 -> int16 (lossless), int32 and double -> float32.
  std::string i8 = {char(-5), char(7), char(-128), char(127)};
  auto r8 =
      thinvol::loadVolume(writeFile("a.nrrd", nrrdHeader("signed char", "2 2 1", "raw") + i8));
  ASSERT_TRUE(r8.ok()) << r8.error().message();
  EXPECT_EQ(VoxelType::I16, r8->type());
  EXPECT_EQ(-128.0, r8->voxel(0, 1, 0));
  std::int32_t i32[4] = {-70000, 1, 2, 70000};
  auto r32 = thinvol::loadVolume(
      writeFile("b.nrrd", nrrdHeader("int", "2 2 1", "raw") +
                              std::string(reinterpret_cast<const char*>(i32), sizeof i32)));
  ASSERT_TRUE(r32.ok()) << r32.error().message();
  EXPECT_EQ(VoxelType::F32, r32->type());
  EXPECT_EQ(-70000.0, r32->voxel(0, 0, 0));
  double d[4] = {0.5, -1.25, 3, 4};
  auto rd = thinvol::loadVolume(
      writeFile("c.nrrd", nrrdHeader("double", "2 2 1", "raw") +
                              std::string(reinterpret_cast<const char*>(d), sizeof d)));
  ASSERT_TRUE(rd.ok()) << rd.error().message();
  EXPECT_EQ(VoxelType::F32, rd->type());
  EXPECT_EQ(-1.25, rd->voxel(1, 0, 0));
}

TEST_F(VolumeIOTest, SingleSliceImageIsOneSliceVolume) {
  std::string header = "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 3 2\nencoding: raw\n\n";
  auto r = thinvol::loadVolume(writeFile("s.nrrd", header + "abcdef"));
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(glm::ivec3(3, 2, 1), r->dims());
  EXPECT_EQ(double('f'), r->voxel(2, 1, 0));
}

// ----------------------------------------------------------- malformed input

TEST_F(VolumeIOTest, TruncatedRawNrrd) {
  fs::path p = writeFile("t.nrrd", nrrdHeader("ushort", "16 16 16", "raw") + std::string(100, 'x'));
  expectFailure(thinvol::loadVolume(p), ErrorCode::BadInput, p,
                "truncated: header declares 8192 bytes");
}

TEST_F(VolumeIOTest, TruncatedNiftiAndMetaImage) {
  Volume v = makeVolume({8, 8, 8}, VoxelType::U16);
  for (const char* name : {"t.nii", "t.mha"}) {
    fs::path p = path(name);
    ASSERT_TRUE(thinvol::saveVolume(v, p, false).ok());
    fs::resize_file(p, fs::file_size(p) - 200);
    expectFailure(thinvol::loadVolume(p), ErrorCode::BadInput, p, "truncated");
  }
}

TEST_F(VolumeIOTest, GzipSizeBombRejectedBeforeAllocation) {
  // 93 bytes of header promise 16 GiB; the budget is set out of the way so
  // that only the compression bound can stop it.
  std::string header = nrrdHeader("uint16", "2048 2048 2048", "gzip");
  fs::path p = writeFile("bomb.nrrd", header + std::string("\x1f\x8b\x08\x00\x00\x00\x00\x00", 8));
  thinvol::VolumeLoadOptions options;
  options.maxMemoryBytes = std::uint64_t(1) << 62;
  expectFailure(thinvol::loadVolume(p, options), ErrorCode::BadInput, p,
                "compressed data has only");
  // With the default budget it is refused as well (by whichever check comes first).
  EXPECT_FALSE(thinvol::loadVolume(p).ok());
}

TEST_F(VolumeIOTest, RawSizeBombRejectedBeforeAllocation) {
  fs::path p = writeFile("bomb.nrrd", nrrdHeader("uint16", "2048 2048 2048", "raw") + "tiny");
  thinvol::VolumeLoadOptions options;
  options.maxMemoryBytes = std::uint64_t(1) << 62;
  expectFailure(thinvol::loadVolume(p, options), ErrorCode::BadInput, p,
                "truncated: header declares 17179869184 bytes");
}

TEST_F(VolumeIOTest, TruncatedGzipStreamFailsCleanly) {
  Volume v = makeVolume({16, 16, 16}, VoxelType::U16);
  fs::path p = path("g.nrrd");
  ASSERT_TRUE(thinvol::saveVolume(v, p, true).ok());
  fs::resize_file(p, fs::file_size(p) - 300);
  expectFailure(thinvol::loadVolume(p), ErrorCode::BadInput, p,
                "truncated: header declares 8192 bytes of voxel data, the gzip stream holds");
  fs::path q = path("g.nii.gz");
  ASSERT_TRUE(thinvol::saveVolume(v, q, true).ok());
  fs::resize_file(q, fs::file_size(q) / 2);
  // niftilib would pad this with zeros and succeed; we check the stream.
  expectFailure(thinvol::loadVolume(q), ErrorCode::BadInput, q, "truncated");
  // Damage inside the stream, with an intact trailer: the CRC tells.
  fs::path c = path("c.nii.gz");
  ASSERT_TRUE(thinvol::saveVolume(v, c, true).ok());
  {
    std::fstream f(c, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(fs::file_size(c) / 2));
    f.write("\xde\xad\xbe\xef\xde\xad\xbe\xef", 8);
  }
  auto damaged = thinvol::loadVolume(c);
  ASSERT_FALSE(damaged.ok());
  EXPECT_EQ(c.string(), damaged.error().where);
  for (const char* name : {"g.mha", "g.tif"}) {
    fs::path m = path(name);
    ASSERT_TRUE(thinvol::saveVolume(v, m, true).ok());
    fs::resize_file(m, fs::file_size(m) / 2);
    auto r = thinvol::loadVolume(m);
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_EQ(m.string(), r.error().where);
    EXPECT_EQ(std::string::npos, r.error().what.find('\n')) << r.error().message();
  }
}

TEST_F(VolumeIOTest, BadType) {
  fs::path p = writeFile("bt.nrrd", nrrdHeader("foo", "4 4 4", "raw") + std::string(64, 'x'));
  expectFailure(thinvol::loadVolume(p), ErrorCode::BadInput, p, "not a readable NRRD file");
  EXPECT_NE(std::string::npos, thinvol::loadVolume(p).error().what.find("foo"));
}

TEST_F(VolumeIOTest, ZeroDimension) {
  fs::path p = writeFile("z.nrrd", nrrdHeader("uchar", "0 4 4", "raw"));
  auto r = thinvol::loadVolume(p);
  expectFailure(r, ErrorCode::BadInput, p, "not a readable NRRD file");
}

TEST_F(VolumeIOTest, NegativeDimension) {
  fs::path p = writeFile("n.nrrd", nrrdHeader("uchar", "-4 4 4", "raw") + std::string(64, 'x'));
  expectFailure(thinvol::loadVolume(p), ErrorCode::BadInput, p, "not a readable NRRD file");
}

TEST_F(VolumeIOTest, NanSpacing) {
  // Our own check, reached directly through the raw reader.
  fs::path p = writeFile("v.raw", std::string(64, 'x'));
  thinvol::VolumeLoadOptions options;
  options.raw = thinvol::RawVolumeSpec{{4, 4, 4}, VoxelType::U8, {NAN, 1, 1}, {0, 0, 0}, false, 0};
  expectFailure(thinvol::loadVolume(p, options), ErrorCode::BadInput, p,
                "invalid spacing (nan, 1, 1)");
  options.raw->spacing = {1, 0, 1};
  expectFailure(thinvol::loadVolume(p, options), ErrorCode::BadInput, p,
                "invalid spacing (1, 0, 1)");
  // MetaImage's parser refuses a NaN spacing outright.
  std::string mha =
      "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementSpacing = nan 1 1\n"
      "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n";
  fs::path m = writeFile("nan.mha", mha + std::string(64, 'x'));
  expectFailure(thinvol::loadVolume(m), ErrorCode::BadInput, m,
                "not a readable MetaImage file: the header cannot be parsed");
  // NRRD: an infinite spacing is an error; NaN means "unknown" in NRRD and
  // ITK reads it as 1, which is what a user of that file asked for.
  fs::path inf = writeFile("inf.nrrd", nrrdHeader("uchar", "4 4 4", "raw", "spacings: inf 1 1\n") +
                                           std::string(64, 'x'));
  expectFailure(thinvol::loadVolume(inf), ErrorCode::BadInput, inf, "spacing (inf) invalid");
  fs::path nan = writeFile("nan.nrrd", nrrdHeader("uchar", "4 4 4", "raw", "spacings: nan 2 3\n") +
                                           std::string(64, 'x'));
  auto r = thinvol::loadVolume(nan);
  ASSERT_TRUE(r.ok()) << r.error().message();
  expectNear(r->spacing(), {1, 2, 3}, 0, "spacing");
}

TEST_F(VolumeIOTest, SingularDirection) {
  fs::path p = writeFile("sing.nrrd", nrrdHeader("uchar", "4 4 4", "raw",
                                                 "space: left-posterior-superior\n"
                                                 "space directions: (1,0,0) (2,0,0) (0,0,1)\n") +
                                          std::string(64, 'x'));
  expectFailure(thinvol::loadVolume(p), ErrorCode::BadInput, p, "singular");
}

TEST_F(VolumeIOTest, EmptyFile) {
  fs::path p = writeFile("e.nrrd", "");
  expectFailure(thinvol::loadVolume(p), ErrorCode::BadInput, p, "empty file");
}

TEST_F(VolumeIOTest, GarbageFiles) {
  std::mt19937 rng(42);
  std::string junk(4096, '\0');
  for (char& c : junk) c = char(rng() & 0xff);
  fs::path a = writeFile("g.nrrd", junk);
  expectFailure(thinvol::loadVolume(a), ErrorCode::BadInput, a, "not a readable NRRD file");
  fs::path b = writeFile("g.nii", junk);
  expectFailure(thinvol::loadVolume(b), ErrorCode::BadInput, b, "not a readable NIfTI file");
  fs::path c = writeFile("g.mha", junk);
  expectFailure(thinvol::loadVolume(c), ErrorCode::BadInput, c, "not a readable MetaImage file");
  fs::path d = writeFile("g.tif", junk);
  expectFailure(thinvol::loadVolume(d), ErrorCode::BadInput, d, "not a readable TIFF file");
  fs::path e = writeFile("g.xyz", junk);
  expectFailure(thinvol::loadVolume(e), ErrorCode::BadInput, e, "unknown volume format '.xyz'");
}

TEST_F(VolumeIOTest, NonexistentPath) {
  fs::path p = path("does-not-exist.nrrd");
  expectFailure(thinvol::loadVolume(p), ErrorCode::Io, p, "no such file");
}

TEST_F(VolumeIOTest, MultiComponent) {
  std::string header =
      "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 3 4 4 4\nkinds: RGB-color domain domain domain\n"
      "encoding: raw\n\n";
  fs::path p = writeFile("rgb.nrrd", header + std::string(3 * 64, 'x'));
  expectFailure(thinvol::loadVolume(p), ErrorCode::Unsupported, p,
                "components per voxel (rgb); only scalar volumes are supported");
}

TEST_F(VolumeIOTest, FourDimensional) {
  std::string header =
      "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 4 4 4 2\nkinds: domain domain domain domain\n"
      "encoding: raw\n\n";
  fs::path p = writeFile("4d.nrrd", header + std::string(128, 'x'));
  expectFailure(thinvol::loadVolume(p), ErrorCode::Unsupported, p, "only 3-d volumes");
}

TEST_F(VolumeIOTest, MemoryBudget) {
  Volume v = makeVolume({16, 16, 16}, VoxelType::U16);  // 8 KiB
  fs::path p = path("b.nrrd");
  ASSERT_TRUE(thinvol::saveVolume(v, p, true).ok());
  thinvol::VolumeLoadOptions options;
  options.maxMemoryBytes = 4096;
  expectFailure(thinvol::loadVolume(p, options), ErrorCode::BadInput, p,
                "volume needs 8.0 KiB, more than the memory budget of 4.0 KiB (--max-memory)");
  options.maxMemoryBytes = 8192;
  EXPECT_TRUE(thinvol::loadVolume(p, options).ok());
  EXPECT_GT(thinvol::defaultMemoryBudget(), 0u);
}

TEST_F(VolumeIOTest, FoldersWithoutSlices) {
  fs::create_directories(path("empty"));
  expectFailure(thinvol::loadVolume(path("empty")), ErrorCode::BadInput, path("empty"),
                "neither a DICOM series nor .tif");
  fs::create_directories(path("mixed"));
  Volume a({4, 4, 1}, VoxelType::U8), b({5, 4, 1}, VoxelType::U8);
  ASSERT_TRUE(thinvol::saveVolume(a, path("mixed") / "a.tif", false).ok());
  ASSERT_TRUE(thinvol::saveVolume(b, path("mixed") / "b.tif", false).ok());
  expectFailure(thinvol::loadVolume(path("mixed")), ErrorCode::BadInput, path("mixed"),
                "slice 'b.tif' is 5x4, slice 'a.tif' is 4x4");
}

// ----------------------------------------------------------------- saving

TEST_F(VolumeIOTest, SaveRefusesUnknownAndDetachedFormats) {
  Volume v = makeVolume({4, 4, 4}, VoxelType::U8);
  auto unknown = thinvol::saveVolume(v, path("v.png"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(int(ErrorCode::BadInput), int(unknown.error().code));
  EXPECT_NE(std::string::npos,
            unknown.error().what.find(
                "unknown volume format '.png' (use .nrrd, .nii, .nii.gz, .mha, .tif)"));
  EXPECT_FALSE(thinvol::saveVolume(v, path("v.mhd")).ok());
  EXPECT_FALSE(thinvol::saveVolume(v, path("v.nhdr")).ok());
  EXPECT_FALSE(thinvol::saveVolume(v, path("no-such-folder") / "v.nrrd").ok());
  // Nothing but the one saved file is left behind (no temporary files).
  ASSERT_TRUE(thinvol::saveVolume(v, path("v.nrrd")).ok());
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(1, files);
}

TEST(VolumeIOParse, ByteSizes) {
  using thinvol::parseByteSize;
  EXPECT_EQ(std::optional<std::uint64_t>(8ull << 30), parseByteSize("8G"));
  EXPECT_EQ(std::optional<std::uint64_t>(512ull << 20), parseByteSize("512M"));
  EXPECT_EQ(std::optional<std::uint64_t>(3ull << 29), parseByteSize("1.5GiB"));
  EXPECT_EQ(std::optional<std::uint64_t>(1024), parseByteSize("1024"));
  EXPECT_EQ(std::optional<std::uint64_t>(2048), parseByteSize("2k"));
  EXPECT_EQ(std::optional<std::uint64_t>(2048), parseByteSize(" 2 KB "));
  EXPECT_EQ(std::optional<std::uint64_t>(1ull << 40), parseByteSize("1tb"));
  EXPECT_EQ(std::optional<std::uint64_t>(0), parseByteSize("0"));
  for (const char* bad : {"", "G", "-1G", "+5", "1.5", "abc", "8X", "8 G B", "1e3", "1..5k",
                          "99999999999999999999", "20000000E"})
    EXPECT_FALSE(parseByteSize(bad).has_value()) << bad;
}
