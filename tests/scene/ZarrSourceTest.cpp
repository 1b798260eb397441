// The Zarr reader against independent writers: Zarr v2 / NGFF 0.4 stores
// written by Debian's python3-zarr, Zarr v3 / NGFF 0.5 stores written by
// zarrita (npm) and sharded v3 arrays written from the spec by a Python
// script. Our reads must equal theirs voxel for voxel, with the placement the
// metadata gives; bad metadata and chunks fail with one line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ZarrFixtures.hpp"
#include "scene/VolumeSource.hpp"

namespace fs = std::filesystem;
using thinvol::ErrorCode;
using thinvol::VoxelType;

namespace {

using thinvol::test::fixtures;
using thinvol::test::readAll;
using thinvol::test::writeAll;

VoxelType typeOf(const std::string& name) {
  if (name == "uint8") return VoxelType::U8;
  if (name == "uint16") return VoxelType::U16;
  if (name == "int16") return VoxelType::I16;
  return VoxelType::F32;
}

// Opens a fixture and checks everything case.json says, level by level.
void checkCase(const std::string& name) {
  const fs::path root = fixtures().dir / name;
  ASSERT_TRUE(fs::exists(root / "case.json")) << name;
  const auto c = nlohmann::json::parse(readAll(root / "case.json"));
  auto src = thinvol::openVolumeSource(root.string());
  ASSERT_TRUE(src.ok()) << src.error().message();
  thinvol::VolumeSource& s = **src;
  EXPECT_EQ(s.type(), typeOf(c["type"])) << name;
  ASSERT_EQ(s.levelCount(), c["levels"].get<int>()) << name;
  if (c.contains("fill")) {
    EXPECT_EQ(s.fillValue(), c["fill"].get<double>()) << name;
  }
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(s.level(0).spacing[axis], c["spacing"][axis].get<double>(), 1e-12)
        << name << " axis " << axis;
    EXPECT_NEAR(s.level(0).origin[axis], c["origin"][axis].get<double>(), 1e-12)
        << name << " axis " << axis;
  }
  for (int l = 0; l < s.levelCount(); ++l) {
    auto v = s.readLevel(l, 1u << 30);
    ASSERT_TRUE(v.ok()) << v.error().message();
    const std::string expected = readAll(root / ("expected" + std::to_string(l) + ".raw"));
    ASSERT_EQ(v->byteSize(), expected.size()) << name << " level " << l;
    const std::size_t vb = thinvol::bytesPerVoxel(s.type());
    for (std::size_t i = 0; i < expected.size(); i += vb)
      if (std::memcmp(v->bytes().data() + i, expected.data() + i, vb) != 0) {
        const glm::ivec3 d = v->dims();
        const std::size_t n = i / vb;
        ADD_FAILURE() << name << " level " << l << ": voxels differ first at (" << n % d.x << ", "
                      << n / d.x % d.y << ", " << n / (std::size_t(d.x) * d.y) << ")";
        break;
      }
    if (l > 0) {  // NGFF: the coarse level's scale and translation
      EXPECT_GT(s.level(l).spacing.x, s.level(0).spacing.x) << name;
    }
  }
  // Random boxes read through readBox equal the same boxes of the whole.
  auto whole = s.readLevel(0, 1u << 30);
  ASSERT_TRUE(whole.ok());
  const glm::ivec3 d = s.level(0).dims;
  const std::size_t vb = thinvol::bytesPerVoxel(s.type());
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    glm::ivec3 lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = int(rng() % unsigned(d[a]));
      hi[a] = lo[a] + 1 + int(rng() % unsigned(d[a] - lo[a]));
    }
    const glm::ivec3 n = hi - lo;
    std::vector<std::byte> box(std::size_t(n.x) * n.y * n.z * vb);
    ASSERT_TRUE(s.readBox(0, lo, hi, box).ok());
    for (int z = 0; z < n.z; ++z)
      for (int y = 0; y < n.y; ++y)
        ASSERT_EQ(
            std::memcmp(box.data() + (std::size_t(z) * n.y + y) * n.x * vb,
                        whole->bytes().data() + whole->linearIndex(lo.x, lo.y + y, lo.z + z) * vb,
                        std::size_t(n.x) * vb),
            0)
            << name << " box row " << y << "," << z;
  }
}

TEST(ZarrSource, V2OmeUint8TwoLevelsUncompressedMicrometres) {
  REQUIRE_PYTHON();
  checkCase("u1_raw_ome");
  auto s = thinvol::openVolumeSource((fixtures().dir / "u1_raw_ome").string());
  ASSERT_TRUE(s.ok());
  EXPECT_EQ((*s)->format(), "ome-zarr v2 (ngff 0.4)");
  EXPECT_EQ((*s)->level(0).dims, glm::ivec3(19, 17, 13));
  EXPECT_EQ((*s)->level(0).chunk, glm::ivec3(7, 6, 5));
  EXPECT_EQ((*s)->level(1).dims, glm::ivec3(10, 9, 7));
  // Level 1: scale doubled, translation at the first coarse voxel's centre.
  EXPECT_NEAR((*s)->level(1).spacing.x, 0.008, 1e-12);
  EXPECT_NEAR((*s)->level(1).origin.x, 0.502, 1e-12);
}
TEST(ZarrSource, V2Uint16BloscLz4SlashSeparator) {
  REQUIRE_PYTHON();
  checkCase("u2_blosc_lz4_slash");
}
TEST(ZarrSource, V2BigEndianBloscZstdBitshuffleFortranOrder) {
  REQUIRE_PYTHON();
  checkCase("u2be_blosc_zstd_bitshuffle_F");
}
TEST(ZarrSource, V2Int16ZstdMissingChunksAreFill) {
  REQUIRE_PYTHON();
  checkCase("i2_zstd_missing_fill");
}
TEST(ZarrSource, V2Float32Gzip) {
  REQUIRE_PYTHON();
  checkCase("f4_gzip");
}
TEST(ZarrSource, V2BareArrayBigEndianFloatZlib) {
  REQUIRE_PYTHON();
  checkCase("f4be_zlib_bare");
}
TEST(ZarrSource, V2FiveDimensionsTakeFirstTimeAndChannel) {
  REQUIRE_PYTHON();
  checkCase("u1_tczyx_blosc_zlib");
}
TEST(ZarrSource, V3ShardedIndexAtEnd) {
  REQUIRE_PYTHON();
  checkCase("v3_sharded_end");
}
TEST(ZarrSource, V3ShardedIndexAtStart) {
  REQUIRE_PYTHON();
  checkCase("v3_sharded_start");
}
TEST(ZarrSource, V3ZarritaUint16ZstdMicrometres) {
  REQUIRE_ZARRITA();
  checkCase("v3_u16_zstd");
}
TEST(ZarrSource, V3ZarritaInt16BloscBigEndianMissingChunks) {
  REQUIRE_ZARRITA();
  checkCase("v3_i16_blosc_be");
}
TEST(ZarrSource, V3ZarritaFloat32BloscBitshuffle) {
  REQUIRE_ZARRITA();
  checkCase("v3_f32_blosc_bitshuffle");
}
TEST(ZarrSource, V3TransposeCodecBareArrayNaNFill) {
  REQUIRE_PYTHON();
  checkCase("v3_transpose_by_spec");
  auto s = thinvol::openVolumeSource((fixtures().dir / "v3_transpose_by_spec").string());
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(std::isnan((*s)->fillValue()));
  EXPECT_EQ((*s)->format(), "zarr v3 array");
}
TEST(ZarrSource, V3ZarritaUint8OneChunk) {
  REQUIRE_ZARRITA();
  checkCase("v3_u8_raw_one_chunk");
}

// A missing chunk is asked for once: after the first read says "absent", a
// file that appears later is not read (and presence() says so).
TEST(ZarrSource, MissingChunksAreNotFetchedTwice) {
  REQUIRE_PYTHON();
  // A copy: the fixtures are shared by the test processes of the build.
  const fs::path tmp =
      fs::temp_directory_path() / ("thinvol-zarr-missing-once-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{tmp};
  fs::copy(fixtures().dir / "i2_zstd_missing_fill", tmp, fs::copy_options::recursive);
  auto s = thinvol::openVolumeSource(tmp.string());
  ASSERT_TRUE(s.ok());
  EXPECT_EQ((*s)->presence(0, glm::ivec3(0, 0, 0)), thinvol::ChunkPresence::Unknown);
  const glm::ivec3 missing(0, 0, 0), stored(1, 0, 0);
  const glm::ivec3 both[] = {missing, stored};
  auto first = (*s)->readChunks(0, both);
  ASSERT_TRUE(first[0].ok() && first[1].ok());
  EXPECT_FALSE(first[0].value().has_value());
  EXPECT_TRUE(first[1].value().has_value());
  EXPECT_EQ((*s)->presence(0, missing), thinvol::ChunkPresence::Absent);
  EXPECT_EQ((*s)->presence(0, stored), thinvol::ChunkPresence::Present);
  writeAll(tmp / "0/0.0.0", "garbage that would fail to decode");
  auto second = (*s)->readChunks(0, std::span(&missing, 1));
  ASSERT_TRUE(second[0].ok()) << second[0].error().message();
  EXPECT_FALSE(second[0].value().has_value());
  // A fresh source does read it, and reports the garbage in one line.
  auto fresh = thinvol::openVolumeSource(tmp.string());
  ASSERT_TRUE(fresh.ok());
  auto third = (*fresh)->readChunks(0, std::span(&missing, 1));
  ASSERT_FALSE(third[0].ok());
  EXPECT_EQ(third[0].error().message().find('\n'), std::string::npos);
  EXPECT_NE(third[0].error().message().find("0.0.0"), std::string::npos)
      << third[0].error().message();
}

// Broken metadata: each variant of a valid .zarray fails to open, with one
// line naming the file; nothing is allocated for declared sizes.
TEST(ZarrSource, BadMetadataFailsWithOneLine) {
  const fs::path dir =
      fs::temp_directory_path() / ("thinvol-zarr-bad-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const nlohmann::json good = {{"zarr_format", 2}, {"shape", {4, 5, 6}},    {"chunks", {2, 2, 2}},
                               {"dtype", "<u2"},   {"compressor", nullptr}, {"fill_value", 0},
                               {"order", "C"},     {"filters", nullptr}};
  struct Variant {
    const char* what;
    std::string json;
    ErrorCode code;
  };
  auto with = [&](const char* key, nlohmann::json v) {
    auto j = good;
    j[key] = v;
    return j.dump();
  };
  const Variant variants[] = {
      {"garbled json", "{\"zarr_format\": 2, \"shape\": [4,", ErrorCode::BadInput},
      {"unsupported dtype", with("dtype", "<u8"), ErrorCode::Unsupported},
      {"structured dtype", with("dtype", nlohmann::json::array({{"a", "<u2"}})),
       ErrorCode::Unsupported},
      {"huge chunk", with("chunks", {1 << 30, 1 << 30, 4}), ErrorCode::Unsupported},
      {"shape beyond 2^31", with("shape", {4, 5, 1ll << 40}), ErrorCode::BadInput},
      {"negative shape", with("shape", {4, -5, 6}), ErrorCode::BadInput},
      {"zero chunk", with("chunks", {2, 0, 2}), ErrorCode::BadInput},
      {"chunk rank", with("chunks", {2, 2}), ErrorCode::BadInput},
      {"shape of strings", with("shape", {"4", 5, 6}), ErrorCode::BadInput},
      {"unknown compressor", with("compressor", {{"id", "lzma"}}), ErrorCode::Unsupported},
      {"filters", with("filters", nlohmann::json::array({{{"id", "delta"}}})),
       ErrorCode::Unsupported},
      {"order", with("order", "K"), ErrorCode::BadInput},
      {"fill for ints", with("fill_value", "NaN"), ErrorCode::BadInput},
      {"fill of wrong type", with("fill_value", nlohmann::json::object()), ErrorCode::BadInput},
      {"zarr_format string", with("zarr_format", "2"), ErrorCode::BadInput},
      // A float out of int's range was converted (undefined behaviour;
      // found by fuzz_zarr_metadata); an integer float is no integer either.
      {"zarr_format 2.2e121", with("zarr_format", 2.2e121), ErrorCode::BadInput},
      {"zarr_format 2.0", with("zarr_format", 2.0), ErrorCode::BadInput},
      {"100 dims", with("shape", std::vector<int>(100, 1)), ErrorCode::BadInput},
  };
  for (const Variant& v : variants) {
    const fs::path arr = dir / v.what;
    fs::create_directories(arr);
    writeAll(arr / ".zarray", v.json);
    auto s = thinvol::openVolumeSource(arr.string());
    ASSERT_FALSE(s.ok()) << v.what;
    EXPECT_EQ(s.error().code, v.code) << v.what << ": " << s.error().message();
    EXPECT_EQ(s.error().message().find('\n'), std::string::npos) << v.what;
    EXPECT_NE(s.error().message().find(".zarray"), std::string::npos)
        << v.what << ": " << s.error().message();
  }
  // Truncated and oversized stored chunks fail on read, one line each.
  const fs::path arr = dir / "chunks";
  fs::create_directories(arr);
  writeAll(arr / ".zarray", good.dump());
  writeAll(arr / "0.0.0", std::string(15, 'x'));  // 16 bytes expected
  writeAll(arr / "0.0.1", std::string(17, 'x'));
  writeAll(arr / "0.0.2", std::string(1 << 20, 'x'));
  auto s = thinvol::openVolumeSource(arr.string());
  ASSERT_TRUE(s.ok()) << s.error().message();
  for (int x = 0; x < 3; ++x) {
    const glm::ivec3 c(x, 0, 0);
    auto r = (*s)->readChunks(0, std::span(&c, 1));
    ASSERT_FALSE(r[0].ok()) << x;
    EXPECT_EQ(r[0].error().message().find('\n'), std::string::npos);
  }
  fs::remove_all(dir);
}

}  // namespace
