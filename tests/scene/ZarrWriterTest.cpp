// The OME-Zarr writer: stores written from small volumes of every voxel type,
// with sizes that are no multiple of the chunk, are read back voxel for voxel
// (with their NGFF scale and translation) by independent readers: Debian's
// zarr-python for Zarr v2, zarrita (JavaScript) for Zarr v3 with and without
// sharding, and thinvol's own reader. Plus: all-fill chunks are not stored,
// the pyramid's shapes and transforms, streaming (each chunk read once, in z
// order), and the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "TempDir.hpp"
#include "scene/Volume.hpp"
#include "scene/VolumeSource.hpp"
#include "scene/ZarrWriter.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using thinvol::Volume;
using thinvol::VoxelType;
using thinvol::ZarrCodecChoice;
using thinvol::ZarrWriteOptions;

namespace {

// The repository root, from this file's path (scene tests get no source dir).
fs::path repoRoot() {
  return fs::path(__FILE__).parent_path().parent_path().parent_path();
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A scroll-like test volume: empty (fill) for x < 16, elsewhere rings of
// varying density with a little texture; the range of each type is used
// (negative int16, fractional float32).
Volume makeVolume(glm::ivec3 dims, VoxelType type) {
  Volume v(dims, type);
  v.setSpacing({0.5, 0.25, 2.0});
  v.setOrigin({-10.0, 3.5, 100.0});
  const glm::dvec3 c = glm::dvec3(dims) * 0.5;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 16; i < dims.x; ++i) {
        const double r = glm::length(glm::dvec2(i - c.x, j - c.y));
        const double u =
            100.0 + 80.0 * std::sin(r * 0.7 + k * 0.3) + (i * 7 + j * 13 + k * 29) % 17;
        double value = u;
        switch (type) {
          case VoxelType::U8:
            break;
          case VoxelType::U16:
            value = u * 230.0;
            break;
          case VoxelType::I16:
            value = (u - 128.0) * 150.0;
            break;
          case VoxelType::F32:
            value = u * 0.37 - 20.0;
            break;
        }
        v.setVoxel(i, j, k, value);
      }
  return v;
}

// The expected next level: 2x2x2 mean, indices clamped, integers rounded
// half up (written independently of the writer, in doubles).
Volume halve(const Volume& f) {
  const glm::ivec3 d = f.dims(), h = (d + 1) / 2;
  Volume c(h, f.type());
  for (int k = 0; k < h.z; ++k)
    for (int j = 0; j < h.y; ++j)
      for (int i = 0; i < h.x; ++i) {
        double s = 0.0;
        for (int dz = 0; dz < 2; ++dz)
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx)
              s += f.voxel(std::min(2 * i + dx, d.x - 1), std::min(2 * j + dy, d.y - 1),
                           std::min(2 * k + dz, d.z - 1));
        c.setVoxel(i, j, k, f.type() == VoxelType::F32 ? s / 8.0 : std::floor((s + 4.0) / 8.0));
      }
  return c;
}

std::vector<Volume> pyramid(const Volume& v, int levels) {
  std::vector<Volume> p;
  p.push_back(v);
  while (int(p.size()) < levels) p.push_back(halve(p.back()));
  return p;
}

void expectSameVoxels(const Volume& want, const std::string& bytes, const std::string& what) {
  ASSERT_EQ(bytes.size(), want.byteSize()) << what;
  if (want.type() != VoxelType::F32) {
    EXPECT_TRUE(std::equal(want.bytes().begin(), want.bytes().end(),
                           reinterpret_cast<const std::byte*>(bytes.data())))
        << what;
    return;
  }
  const auto* got = reinterpret_cast<const float*>(bytes.data());
  std::size_t bad = 0;
  for (std::size_t n = 0; n < want.voxelCount(); ++n) {
    float w;
    std::memcpy(&w, want.bytes().data() + 4 * n, 4);
    if (std::abs(got[n] - w) > 1e-5f * (1.0f + std::abs(w))) ++bad;
  }
  EXPECT_EQ(bad, 0u) << what;
}

// The scale and translation of each dataset, x y z order, in the multiscale.
void expectTransforms(const json& multiscale, const thinvol::ZarrWriteStats& stats,
                      const Volume& v) {
  ASSERT_EQ(multiscale["datasets"].size(), stats.levels.size());
  ASSERT_EQ(multiscale["axes"].size(), 3u);
  EXPECT_EQ(multiscale["axes"][2]["name"], "x");
  EXPECT_EQ(multiscale["axes"][0]["unit"], "millimeter");
  glm::dvec3 factor(1.0);
  for (std::size_t l = 0; l < stats.levels.size(); ++l) {
    const json& ds = multiscale["datasets"][l];
    EXPECT_EQ(ds["path"], std::to_string(l));
    const json& t = ds["coordinateTransformations"];
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0]["type"], "scale");
    EXPECT_EQ(t[1]["type"], "translation");
    for (int a = 0; a < 3; ++a) {
      const double scale = v.spacing()[a] * factor[a];
      const double trans = v.origin()[a] + (factor[a] - 1.0) / 2.0 * v.spacing()[a];
      EXPECT_DOUBLE_EQ(t[0]["scale"][2 - a].get<double>(), scale) << "level " << l << " axis " << a;
      EXPECT_DOUBLE_EQ(t[1]["translation"][2 - a].get<double>(), trans)
          << "level " << l << " axis " << a;
    }
    if (l + 1 < stats.levels.size())
      for (int a = 0; a < 3; ++a)
        if (stats.levels[l].dims[a] > 1) factor[a] *= 2.0;
  }
}

const char* typeName(VoxelType t) {
  return t == VoxelType::U8    ? "uint8"
         : t == VoxelType::U16 ? "uint16"
         : t == VoxelType::I16 ? "int16"
                               : "float32";
}

// The folder of a failed test stays for a look at the stores.
class ZarrWriterTest : public thinvol::test::TempDirTest {
 protected:
  ZarrWriterTest() : TempDirTest("thinvol-zarrw", /*keepOnFailure=*/true) {}

  thinvol::ZarrWriteStats write(const Volume& v, const fs::path& out, const ZarrWriteOptions& o) {
    auto src = thinvol::makeMemorySource(v, glm::ivec3(7, 5, 3), "test.nrrd");
    auto r = thinvol::writeOmeZarr(*src, out, o);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message());
    return r.ok() ? *r : thinvol::ZarrWriteStats{};
  }

  // Runs a reader script over every level; returns its JSON line.
  json readAll(const std::string& reader, const fs::path& store, std::size_t levels,
               const std::string& tag) {
    std::string cmd = reader + " " + store.string();
    for (std::size_t l = 0; l < levels; ++l)
      cmd += " " + std::to_string(l) + " " +
             (dir_ / (tag + "-" + std::to_string(l) + ".raw")).string();
    const fs::path out = dir_ / (tag + ".json"), err = dir_ / (tag + ".err");
    const int rc = std::system((cmd + " >" + out.string() + " 2>" + err.string()).c_str());
    EXPECT_EQ(rc, 0) << cmd << "\n" << slurp(err);
    if (rc != 0) return json();
    return json::parse(slurp(out));
  }

  void checkStore(const std::string& reader, const fs::path& store, const Volume& v,
                  const thinvol::ZarrWriteStats& stats, const std::string& tag, bool v3) {
    const json j = readAll(reader, store, stats.levels.size(), tag);
    if (j.is_null()) return;
    const auto want = pyramid(v, int(stats.levels.size()));
    for (std::size_t l = 0; l < want.size(); ++l) {
      const glm::ivec3 d = want[l].dims();
      EXPECT_EQ(j["arrays"][l]["shape"], json::array({d.z, d.y, d.x})) << tag;
      EXPECT_EQ(stats.levels[l].dims, d) << tag;
      expectSameVoxels(want[l], slurp(dir_ / (tag + "-" + std::to_string(l) + ".raw")),
                       tag + " level " + std::to_string(l));
    }
    const json& ms =
        v3 ? j["attributes"]["ome"]["multiscales"][0] : j["attributes"]["multiscales"][0];
    if (v3)
      EXPECT_EQ(j["attributes"]["ome"]["version"], "0.5");
    else
      EXPECT_EQ(ms["version"], "0.4");
    expectTransforms(ms, stats, v);
  }
};

const glm::ivec3 kDims(37, 29, 23);  // chunk 8: 5 x 4 x 3 chunks, partial at every far edge

// One test per voxel type, so that ctest runs them side by side.
class ZarrWriterReaders : public ZarrWriterTest, public ::testing::WithParamInterface<VoxelType> {};

TEST_P(ZarrWriterReaders, ZarrPythonReadsV2EveryCodec) {
  if (std::system("/usr/bin/python3 -c 'import zarr' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 with zarr is missing";
  const std::string reader =
      "/usr/bin/python3 " + (repoRoot() / "tests/scene/zarr_read.py").string();
  const VoxelType t = GetParam();
  const Volume v = makeVolume(kDims, t);
  for (ZarrCodecChoice c : {ZarrCodecChoice::None, ZarrCodecChoice::BloscLz4,
                            ZarrCodecChoice::BloscZstd, ZarrCodecChoice::Zstd}) {
    ZarrWriteOptions o;
    o.chunk = 8;
    o.codec = c;
    const std::string tag = std::string(typeName(t)) + "-" + std::string(thinvol::toString(c));
    const fs::path store = dir_ / (tag + ".zarr");
    const auto stats = write(v, store, o);
    ASSERT_EQ(stats.levels.size(), 4u) << tag;  // 37 -> 19 -> 10 -> 5 <= 8
    checkStore(reader, store, v, stats, tag, false);
    const json zarray = json::parse(slurp(store / "0" / ".zarray"));
    EXPECT_EQ(zarray["chunks"], json::array({8, 8, 8}));
    EXPECT_EQ(zarray["dimension_separator"], "/");
  }
}

TEST_P(ZarrWriterReaders, ZarritaReadsV3EveryCodecAndSharding) {
  const fs::path modules = repoRoot() / ".deps/npm/node_modules";
  if (std::system("node --version >/dev/null 2>&1") != 0 ||
      !fs::exists(modules / "zarrita/package.json") ||
      !fs::exists(modules / "@zarrita/storage/package.json"))
    GTEST_SKIP() << "node or zarrita (scripts/setup.sh installs it in .deps/npm) is missing";
  const std::string reader = "node " + (repoRoot() / "tests/scene/zarrita_read.mjs").string();
  const VoxelType t = GetParam();
  const Volume v = makeVolume(kDims, t);
  // Every codec unsharded; shards of 2 (partial at the far edges) and of 3
  // chunks with one codec each.
  const std::vector<std::pair<ZarrCodecChoice, int>> cases = {
      {ZarrCodecChoice::None, 0},
      {ZarrCodecChoice::BloscLz4, 0},
      {ZarrCodecChoice::BloscZstd, 0},
      {ZarrCodecChoice::Zstd, 0},
      {ZarrCodecChoice::BloscLz4, 2},
      {t == VoxelType::U8 ? ZarrCodecChoice::None : ZarrCodecChoice::Zstd, 3}};
  for (const auto& [c, shards] : cases) {
    ZarrWriteOptions o;
    o.chunk = 8;
    o.codec = c;
    o.zarrFormat = 3;
    o.shards = shards;
    const std::string tag = std::string(typeName(t)) + "-" + std::string(thinvol::toString(c)) +
                            "-s" + std::to_string(shards);
    const fs::path store = dir_ / (tag + ".zarr");
    const auto stats = write(v, store, o);
    checkStore(reader, store, v, stats, tag, true);
    const json meta = json::parse(slurp(store / "0" / "zarr.json"));
    EXPECT_EQ(meta["data_type"], typeName(t));
    EXPECT_EQ(meta["dimension_names"], json::array({"z", "y", "x"}));
    EXPECT_EQ(meta["codecs"][0].contains("configuration"), t != VoxelType::U8 || shards > 0);
    if (shards) {
      EXPECT_EQ(meta["codecs"][0]["name"], "sharding_indexed");
      EXPECT_GT(stats.shardsWritten, 0u);
      // Chunk columns 0 and 1 (x < 16) are empty: with shards of 2 the
      // first shard column is not written at all.
      EXPECT_EQ(fs::exists(store / "0/c/0/0/0"), shards == 3) << tag;
      EXPECT_TRUE(fs::exists(store / "0/c/0/0/1")) << tag;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Types, ZarrWriterReaders,
                         ::testing::Values(VoxelType::U8, VoxelType::U16, VoxelType::I16,
                                           VoxelType::F32),
                         [](const auto& info) { return std::string(typeName(info.param)); });

// The store read back by thinvol's own reader (openVolumeSource).
TEST_F(ZarrWriterTest, ThinvolReaderReadsBothFormats) {
  const Volume v = makeVolume(kDims, VoxelType::I16);
  // An odd chunk depth: z pairs straddle slabs (a slice waits for its partner).
  for (auto [format, chunk] : {std::pair{2, 8}, std::pair{3, 8}, std::pair{2, 5}}) {
    ZarrWriteOptions o;
    o.chunk = chunk;
    o.zarrFormat = format;
    o.shards = format == 3 ? 2 : 0;
    const fs::path store =
        dir_ / ("v" + std::to_string(format) + "-" + std::to_string(chunk) + ".zarr");
    const auto stats = write(v, store, o);
    auto src = thinvol::openVolumeSource(store.string());
    ASSERT_TRUE(src.ok()) << src.error().message();
    ASSERT_EQ((*src)->levelCount(), int(stats.levels.size()));
    const auto want = pyramid(v, int(stats.levels.size()));
    for (int l = 0; l < (*src)->levelCount(); ++l) {
      const thinvol::SourceLevel& sl = (*src)->level(l);
      EXPECT_EQ(sl.dims, want[std::size_t(l)].dims());
      EXPECT_NEAR(sl.spacing.x, stats.levels[std::size_t(l)].scale.x, 1e-12);
      EXPECT_NEAR(sl.origin.z, stats.levels[std::size_t(l)].translation.z, 1e-9);
      auto got = (*src)->readLevel(l, std::uint64_t(1) << 30);
      ASSERT_TRUE(got.ok()) << got.error().message();
      EXPECT_TRUE(std::equal(got->bytes().begin(), got->bytes().end(),
                             want[std::size_t(l)].bytes().begin()))
          << "format " << format << " level " << l;
    }
  }
}

TEST_F(ZarrWriterTest, AllFillChunksAreNotWritten) {
  const Volume v = makeVolume(kDims, VoxelType::U16);
  ZarrWriteOptions o;
  o.chunk = 8;
  o.levels = 1;
  const auto stats = write(v, dir_ / "s.zarr", o);
  // x < 16 is empty: chunk columns 0 and 1 (of 5) are fill, 4 x 3 chunks each.
  EXPECT_EQ(stats.chunksSkipped, 2u * 4u * 3u);
  EXPECT_EQ(stats.chunksWritten, 3u * 4u * 3u);
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "s.zarr" / "0"))
    if (e.is_regular_file() && e.path().filename() != ".zarray") ++files;
  EXPECT_EQ(files, stats.chunksWritten);
  EXPECT_FALSE(fs::exists(dir_ / "s.zarr/0/0/0/0"));
  EXPECT_FALSE(fs::exists(dir_ / "s.zarr/0/2/3/1"));
  EXPECT_TRUE(fs::exists(dir_ / "s.zarr/0/2/3/2"));
  // No temporaries are left.
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "s.zarr"))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  // An all-empty volume stores no chunk at all, yet is a complete store.
  const auto empty = write(Volume(glm::ivec3(20, 20, 20), VoxelType::U8), dir_ / "e.zarr", o);
  EXPECT_EQ(empty.chunksWritten, 0u);
  EXPECT_TRUE(fs::exists(dir_ / "e.zarr/.zgroup"));
}

TEST_F(ZarrWriterTest, LevelShapesAndScales) {
  // A single slice: z is never halved, and its scale stays.
  Volume flat = makeVolume(glm::ivec3(70, 33, 1), VoxelType::U8);
  ZarrWriteOptions o;
  o.chunk = 16;
  auto stats = write(flat, dir_ / "flat.zarr", o);
  ASSERT_EQ(stats.levels.size(), 4u);  // 70 -> 35 -> 18 -> 9 <= 16
  const std::vector<glm::ivec3> dims = {{70, 33, 1}, {35, 17, 1}, {18, 9, 1}, {9, 5, 1}};
  for (std::size_t l = 0; l < dims.size(); ++l) {
    EXPECT_EQ(stats.levels[l].dims, dims[l]);
    EXPECT_EQ(stats.levels[l].chunk, glm::min(glm::ivec3(16), dims[l]));
    EXPECT_DOUBLE_EQ(stats.levels[l].scale.x, 0.5 * double(1 << l));
    EXPECT_DOUBLE_EQ(stats.levels[l].scale.z, 2.0);
    EXPECT_DOUBLE_EQ(stats.levels[l].translation.z, 100.0);
    EXPECT_DOUBLE_EQ(stats.levels[l].translation.x, -10.0 + (double(1 << l) - 1.0) / 2.0 * 0.5);
  }
  // --levels N gives exactly N, down to one voxel and no further.
  o.levels = 2;
  EXPECT_EQ(write(flat, dir_ / "two.zarr", o).levels.size(), 2u);
  o.levels = 20;
  stats = write(flat, dir_ / "many.zarr", o);
  EXPECT_EQ(stats.levels.back().dims, glm::ivec3(1));
  EXPECT_LT(stats.levels.size(), 20u);
  EXPECT_FALSE(stats.notes.empty());
}

TEST_F(ZarrWriterTest, DirectionIsReportedNotWritten) {
  Volume v = makeVolume(glm::ivec3(20, 20, 20), VoxelType::U8);
  v.setDirection(glm::dmat3(0, 1, 0, -1, 0, 0, 0, 0, 1));
  ZarrWriteOptions o;
  o.chunk = 16;
  const auto stats = write(v, dir_ / "d.zarr", o);
  ASSERT_EQ(stats.notes.size(), 1u);
  EXPECT_NE(stats.notes[0].find("direction"), std::string::npos);
  EXPECT_EQ(
      write(makeVolume(glm::ivec3(20, 20, 20), VoxelType::U8), dir_ / "i.zarr", o).notes.size(),
      0u);
}

// Records the chunks requested from a memory source.
class RecordingSource final : public thinvol::VolumeSource {
 public:
  explicit RecordingSource(const Volume& v) : inner_(thinvol::makeMemorySource(v, glm::ivec3(8))) {
    name_ = "recording";
    type_ = v.type();
    levels_.push_back(inner_->level(0));
  }
  std::vector<thinvol::Result<thinvol::ChunkData>> readChunks(
      int level, std::span<const glm::ivec3> chunks) override {
    std::lock_guard lock(m_);
    requests.insert(requests.end(), chunks.begin(), chunks.end());
    return inner_->readChunks(level, chunks);
  }
  std::vector<glm::ivec3> requests;

 private:
  std::unique_ptr<thinvol::VolumeSource> inner_;
  std::mutex m_;
};

TEST_F(ZarrWriterTest, StreamsEachSourceChunkOnceInZOrder) {
  const Volume v = makeVolume(glm::ivec3(40, 24, 64), VoxelType::U16);
  RecordingSource src(v);
  ZarrWriteOptions o;
  o.chunk = 8;
  std::vector<double> fractions;
  auto r =
      thinvol::writeOmeZarr(src, dir_ / "r.zarr", o, [&](double f) { fractions.push_back(f); });
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(src.requests.size(), std::size_t(5 * 3 * 8));
  std::set<std::tuple<int, int, int>> seen;
  int lastZ = 0;
  for (glm::ivec3 c : src.requests) {
    EXPECT_TRUE(seen.insert({c.x, c.y, c.z}).second) << "chunk read twice";
    EXPECT_GE(c.z, lastZ);
    lastZ = c.z;
  }
  ASSERT_FALSE(fractions.empty());
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
}

TEST_F(ZarrWriterTest, Refusals) {
  const Volume v = makeVolume(glm::ivec3(20, 20, 20), VoxelType::U8);
  auto src = thinvol::makeMemorySource(v);
  ZarrWriteOptions o;
  fs::create_directories(dir_ / "full");
  std::ofstream(dir_ / "full" / "x") << "x";
  auto r = thinvol::writeOmeZarr(*src, dir_ / "full", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().what.find("not an empty folder"), std::string::npos);
  o.shards = 2;
  r = thinvol::writeOmeZarr(*src, dir_ / "a.zarr", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().what.find("zarr format 3"), std::string::npos);
  o = {};
  o.chunk = 0;
  EXPECT_FALSE(thinvol::writeOmeZarr(*src, dir_ / "b.zarr", o).ok());
  EXPECT_FALSE(fs::exists(dir_ / "a.zarr"));
  EXPECT_FALSE(fs::exists(dir_ / "b.zarr"));
}

}  // namespace

// Slices too large for the memory budget: the store is written in tiles
// (bands of rows, or chunk columns when a band does not fit), each coarser
// level from the one above read back; every file equals the streaming
// order's, byte for byte.
TEST_F(ZarrWriterTest, TiledOrderWritesTheSameStore) {
  auto files = [](const fs::path& root) {
    std::map<std::string, std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(root))
      if (e.is_regular_file()) {
        std::ifstream f(e.path(), std::ios::binary);
        std::stringstream ss;
        ss << f.rdbuf();
        out[fs::relative(e.path(), root).string()] = ss.str();
      }
    return out;
  };
  for (VoxelType t : {VoxelType::U16, VoxelType::F32})
    for (int format : {2, 3}) {
      const Volume v = makeVolume(kDims, t);
      ZarrWriteOptions o;
      o.chunk = 8;
      o.zarrFormat = format;
      const std::string tag = std::string(typeName(t)) + "-v" + std::to_string(format);
      const auto streamed = write(v, dir_ / (tag + "-streamed.zarr"), o);
      EXPECT_FALSE(streamed.tiled);
      for (std::uint64_t budget : {std::uint64_t(16) << 10, std::uint64_t(40) << 10}) {
        o.memoryBudget = budget;
        const fs::path out = dir_ / (tag + "-tiled-" + std::to_string(budget) + ".zarr");
        const auto tiled = write(v, out, o);
        EXPECT_TRUE(tiled.tiled) << tag;
        EXPECT_EQ(tiled.chunksWritten, streamed.chunksWritten) << tag;
        EXPECT_EQ(tiled.chunksSkipped, streamed.chunksSkipped) << tag;
        EXPECT_EQ(tiled.bytesRead, streamed.bytesRead) << tag;
        const auto a = files(dir_ / (tag + "-streamed.zarr")), b = files(out);
        ASSERT_EQ(a.size(), b.size()) << tag;
        for (const auto& [name, bytes] : a) {
          auto it = b.find(name);
          ASSERT_NE(it, b.end()) << tag << ": " << name;
          EXPECT_TRUE(it->second == bytes) << tag << " budget " << budget << ": " << name;
        }
      }
      // Sharded stores need the streaming order: one clear refusal.
      o.memoryBudget = std::uint64_t(16) << 10;
      if (format == 3) {
        o.shards = 2;
        auto src = thinvol::makeMemorySource(v, glm::ivec3(8));
        auto r = thinvol::writeOmeZarr(*src, dir_ / (tag + "-sharded.zarr"), o);
        ASSERT_FALSE(r.ok());
        EXPECT_NE(r.error().message().find("sharded"), std::string::npos) << r.error().message();
      }
    }
}
