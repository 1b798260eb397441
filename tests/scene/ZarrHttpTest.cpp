// OME-Zarr over HTTP: the fixture stores of ZarrFixtures.hpp (python3-zarr,
// zarrita, the sharding spec) served from 127.0.0.1 by the test server
// (HttpTestServer.hpp) must read exactly as the same folders do. Sharded
// arrays are read with byte ranges, each shard index once per source; an
// absent chunk is asked for once; 404 and 403 are fill; a persistent 500, a
// broken metadata answer or a dead server fail with one line in bounded time;
// chunk reads run many at a time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "HttpTestServer.hpp"
#include "ZarrFixtures.hpp"
#include "scene/VolumeSource.hpp"

namespace fs = std::filesystem;
using thinvol::Volume;
using thinvol::VolumeSource;
using thinvol::test::fixtures;
using thinvol::test::HttpTestServer;
using thinvol::test::readAll;
using thinvol::test::writeAll;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::uint64_t kMaxLevelBytes = std::uint64_t(1) << 30;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::unique_ptr<VolumeSource> openOrFail(const std::string& pathOrUrl) {
  auto s = thinvol::openVolumeSource(pathOrUrl);
  if (!s.ok()) {
    ADD_FAILURE() << pathOrUrl << ": " << s.error().message();
    return nullptr;
  }
  return std::move(s).value();
}

void expectSameVoxels(const Volume& expected, const Volume& actual, const std::string& what) {
  ASSERT_EQ(actual.dims(), expected.dims()) << what;
  ASSERT_EQ(actual.type(), expected.type()) << what;
  const auto a = actual.bytes(), e = expected.bytes();
  ASSERT_EQ(a.size(), e.size()) << what;
  const auto diff = std::mismatch(a.begin(), a.end(), e.begin());
  EXPECT_TRUE(diff.first == a.end())
      << what << ": bytes differ first at byte " << (diff.first - a.begin()) << " of " << a.size();
}

// Everything the source reports, and every voxel of every level.
void expectSameSource(VolumeSource& local, VolumeSource& remote, const std::string& what) {
  EXPECT_EQ(remote.format(), local.format()) << what;
  EXPECT_EQ(remote.type(), local.type()) << what;
  if (std::isnan(local.fillValue())) {
    EXPECT_TRUE(std::isnan(remote.fillValue())) << what;
  } else {
    EXPECT_EQ(remote.fillValue(), local.fillValue()) << what;
  }
  ASSERT_EQ(remote.levelCount(), local.levelCount()) << what;
  for (int l = 0; l < local.levelCount(); ++l) {
    const std::string level = what + " level " + std::to_string(l);
    const thinvol::SourceLevel &a = local.level(l), &b = remote.level(l);
    EXPECT_EQ(b.dims, a.dims) << level;
    EXPECT_EQ(b.chunk, a.chunk) << level;
    EXPECT_EQ(b.spacing, a.spacing) << level;
    EXPECT_EQ(b.origin, a.origin) << level;
    EXPECT_EQ(b.direction, a.direction) << level;
    auto lv = local.readLevel(l, kMaxLevelBytes);
    ASSERT_TRUE(lv.ok()) << level << ": " << lv.error().message();
    auto rv = remote.readLevel(l, kMaxLevelBytes);
    ASSERT_TRUE(rv.ok()) << level << ": " << rv.error().message();
    ASSERT_NO_FATAL_FAILURE(expectSameVoxels(*lv, *rv, level));
  }
}

std::size_t maxConcurrency(const std::vector<nlohmann::json>& log) {
  std::size_t n = 0;
  for (const auto& e : log) n = std::max(n, e["concurrent"].get<std::size_t>());
  return n;
}

// Copies of fixtures made here, beside them so that one server serves both:
// made once per build and then only read, like the fixtures. Several test
// processes may make one at once: each copies to its own name, the first
// rename publishes, the others drop their copy.
// u1_raw_ome (2 levels) without three chunks: two of level 0, one of level 1.
const char* const kMissingCopy = "http_u1_raw_ome_missing";
const char* const kMissingKeys[] = {"0/1.1.1", "0/2.2.2", "1/0.1.1"};

fs::path missingChunkCopy() {
  const fs::path dst = fixtures().dir / kMissingCopy;
  if (!fs::exists(dst)) {
    const fs::path tmp =
        fixtures().dir / (std::string(kMissingCopy) + ".tmp-" + std::to_string(::getpid()));
    fs::remove_all(tmp);
    fs::copy(fixtures().dir / "u1_raw_ome", tmp, fs::copy_options::recursive);
    for (const char* key : kMissingKeys)
      if (!fs::remove(tmp / key)) ADD_FAILURE() << "u1_raw_ome has no chunk " << key;
    std::error_code ec;
    fs::rename(tmp, dst, ec);  // fails when another process published first
    fs::remove_all(tmp, ec);
  }
  return dst;
}

// What a sharded fixture's folder says about its shards: the exact Range
// header of each shard's index, each stored inner chunk's range per shard
// (the log's path), and the shards that are not stored.
struct ShardLayout {
  std::string indexRange;
  std::map<std::string, std::set<std::string>> innerRanges;  // stored shards
  std::set<std::string> absentShards;
};

ShardLayout shardLayout(const std::string& name) {
  const fs::path array = fixtures().dir / name / "0";
  const auto meta = nlohmann::json::parse(readAll(array / "zarr.json"));
  const auto shape = meta["shape"].get<std::vector<std::uint64_t>>();
  const auto shard =
      meta["chunk_grid"]["configuration"]["chunk_shape"].get<std::vector<std::uint64_t>>();
  const auto& sharding = meta["codecs"][0]["configuration"];
  const auto inner = sharding["chunk_shape"].get<std::vector<std::uint64_t>>();
  std::uint64_t perShard = 1;
  for (std::size_t d = 0; d < 3; ++d) perShard *= shard[d] / inner[d];
  std::uint64_t indexBytes = perShard * 16;
  for (const auto& c : sharding["index_codecs"]) indexBytes += c["name"] == "crc32c" ? 4 : 0;
  const bool atEnd = sharding["index_location"] == "end";
  ShardLayout out;
  out.indexRange =
      atEnd ? "bytes=-" + std::to_string(indexBytes) : "bytes=0-" + std::to_string(indexBytes - 1);
  for (std::uint64_t z = 0; z * shard[0] < shape[0]; ++z)
    for (std::uint64_t y = 0; y * shard[1] < shape[1]; ++y)
      for (std::uint64_t x = 0; x * shard[2] < shape[2]; ++x) {
        const std::string key =
            "c/" + std::to_string(z) + "/" + std::to_string(y) + "/" + std::to_string(x);
        const std::string logPath = "/" + name + "/0/" + key;
        if (!fs::exists(array / key)) {
          out.absentShards.insert(logPath);
          continue;
        }
        const std::string blob = readAll(array / key);
        const std::size_t at = atEnd ? blob.size() - std::size_t(indexBytes) : 0;
        auto& ranges = out.innerRanges[logPath];
        for (std::uint64_t e = 0; e < perShard; ++e) {
          std::uint64_t entry[2];
          std::memcpy(entry, blob.data() + at + e * 16, 16);  // little endian, as we are
          if (entry[0] == ~std::uint64_t(0) && entry[1] == ~std::uint64_t(0)) continue;
          ranges.insert("bytes=" + std::to_string(entry[0]) + "-" +
                        std::to_string(entry[0] + entry[1] - 1));
        }
      }
  return out;
}

// Requests to the shards of a log: per path, how often each Range header.
std::map<std::string, std::map<std::string, int>> shardRequests(
    const std::vector<nlohmann::json>& log, const std::string& name) {
  const std::string prefix = "/" + name + "/0/c/";
  std::map<std::string, std::map<std::string, int>> out;
  for (const auto& e : log) {
    const std::string path = e["path"].get<std::string>();
    if (path.rfind(prefix, 0) != 0) continue;
    ++out[path][e["range"].is_null() ? "(whole)" : e["range"].get<std::string>()];
  }
  return out;
}

class ZarrHttpTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { thinvol::test::bypassProxyForLoopback(); }

  // Serves folder (the fixtures by default) with these flags.
  void serve(const std::vector<std::string>& flags = {}, fs::path folder = {}) {
    url_ = server_.start(folder.empty() ? fixtures().dir : folder, flags);
    ASSERT_FALSE(url_.empty()) << server_.error();
  }

  std::string urlOf(const std::string& name) const { return url_ + "/" + name; }

  // The log entries of one path, for failure messages.
  std::string logOf(const std::string& path) const {
    std::string out;
    for (const auto& e : server_.requestLog())
      if (e["path"] == path) out += e.dump() + " ";
    return out;
  }

  // The fixture from its folder and from its URL, equal in all they report.
  void expectSameOverHttp(const std::string& name) {
    auto local = openOrFail((fixtures().dir / name).string());
    auto remote = openOrFail(urlOf(name));
    ASSERT_TRUE(local && remote) << name;
    ASSERT_NO_FATAL_FAILURE(expectSameSource(*local, *remote, name));
  }

  // Reads every level of a fresh source of the URL twice: each missing
  // chunk (key) must be asked for once, the stored one twice.
  void expectMissingAskedOnce(const std::string& name, const std::vector<std::string>& missing,
                              const std::string& stored) {
    std::map<std::string, std::size_t> before;
    for (const std::string& key : missing)
      before[key] = server_.requestsFor("/" + name + "/" + key);
    before[stored] = server_.requestsFor("/" + name + "/" + stored);
    auto remote = openOrFail(urlOf(name));
    ASSERT_TRUE(remote);
    for (int round = 0; round < 2; ++round)
      for (int l = 0; l < remote->levelCount(); ++l) {
        auto v = remote->readLevel(l, kMaxLevelBytes);
        ASSERT_TRUE(v.ok()) << v.error().message();
      }
    for (const std::string& key : missing)
      EXPECT_EQ(server_.requestsFor("/" + name + "/" + key) - before[key], 1u)
          << name << ": " << key << "; log: " << logOf("/" + name + "/" + key);
    EXPECT_EQ(server_.requestsFor("/" + name + "/" + stored) - before[stored], 2u)
        << name << ": " << stored;
  }

  void checkSharded(const std::string& name);

  HttpTestServer server_;
  std::string url_;
};

TEST_F(ZarrHttpTest, V2OmeTwoLevelsWithMissingChunksReadAsLocally) {
  REQUIRE_PYTHON();
  missingChunkCopy();
  ASSERT_NO_FATAL_FAILURE(serve());
  ASSERT_NO_FATAL_FAILURE(expectSameOverHttp(kMissingCopy));
  ASSERT_NO_FATAL_FAILURE(expectSameOverHttp("u1_raw_ome"));
  ASSERT_NO_FATAL_FAILURE(expectSameOverHttp("i2_zstd_missing_fill"));  // fill -7
  ASSERT_NO_FATAL_FAILURE(expectMissingAskedOnce(
      kMissingCopy, std::vector<std::string>(std::begin(kMissingKeys), std::end(kMissingKeys)),
      "0/0.0.0"));
}

TEST_F(ZarrHttpTest, V3ZarritaStoresReadAsLocally) {
  REQUIRE_ZARRITA();
  ASSERT_NO_FATAL_FAILURE(serve());
  for (const char* name :
       {"v3_u16_zstd", "v3_i16_blosc_be", "v3_f32_blosc_bitshuffle", "v3_u8_raw_one_chunk"})
    ASSERT_NO_FATAL_FAILURE(expectSameOverHttp(name));
  // write_v3_fixtures.mjs deletes these two.
  ASSERT_NO_FATAL_FAILURE(
      expectMissingAskedOnce("v3_i16_blosc_be", {"0/c/0/0/0", "0/c/1/1/1"}, "0/c/0/0/1"));
}

// Equal voxels; then the log: only range requests to the shards, each
// shard's index (the absent shard's too) exactly once per source, each
// stored inner chunk's exact range once per read, empty inner chunks never.
void ZarrHttpTest::checkSharded(const std::string& name) {
  const ShardLayout layout = shardLayout(name);
  ASSERT_EQ(layout.absentShards.size(), 1u) << name << ": the fixture drops one shard";
  ASSERT_NO_FATAL_FAILURE(serve());
  auto local = openOrFail((fixtures().dir / name).string());
  auto remote = openOrFail(urlOf(name));
  ASSERT_TRUE(local && remote);
  ASSERT_NO_FATAL_FAILURE(expectSameSource(*local, *remote, name));  // one read

  // reads: how many times this source's level was read; sources: how many
  // sources have read it.
  auto expectRequests = [&](int reads, int sources, const std::string& when) {
    const auto requests = shardRequests(server_.requestLog(), name);
    for (const std::string& shard : layout.absentShards) {
      const auto it = requests.find(shard);
      ASSERT_TRUE(it != requests.end()) << when << ": " << shard << " never asked for";
      EXPECT_EQ(it->second, (std::map<std::string, int>{{layout.indexRange, sources}}))
          << when << ": an absent shard is asked for its index, once per source";
    }
    std::size_t inner = 0;
    for (const auto& [shard, ranges] : layout.innerRanges) {
      std::map<std::string, int> expected{{layout.indexRange, sources}};
      for (const std::string& r : ranges) expected[r] = reads;
      inner += ranges.size();
      const auto it = requests.find(shard);
      ASSERT_TRUE(it != requests.end()) << when << ": " << shard << " never asked for";
      EXPECT_EQ(it->second, expected) << when << ": " << shard;
    }
    EXPECT_EQ(requests.size(), layout.absentShards.size() + layout.innerRanges.size()) << when;
    EXPECT_GT(inner, layout.innerRanges.size()) << "several inner chunks per shard";
  };
  ASSERT_NO_FATAL_FAILURE(expectRequests(1, 1, "first read"));
  auto again = remote->readLevel(0, kMaxLevelBytes);
  ASSERT_TRUE(again.ok()) << again.error().message();
  ASSERT_NO_FATAL_FAILURE(expectRequests(2, 1, "second read, same source"));
  auto other = openOrFail(urlOf(name));
  ASSERT_TRUE(other);
  auto third = other->readLevel(0, kMaxLevelBytes);
  ASSERT_TRUE(third.ok()) << third.error().message();
  ASSERT_NO_FATAL_FAILURE(expectRequests(3, 2, "a second source"));
  ASSERT_NO_FATAL_FAILURE(expectSameVoxels(*again, *third, name + " read again"));
}

TEST_F(ZarrHttpTest, ShardedIndexAtEndReadsByteRanges) {
  REQUIRE_PYTHON();
  checkSharded("v3_sharded_end");
}

TEST_F(ZarrHttpTest, ShardedIndexAtStartReadsByteRanges) {
  REQUIRE_PYTHON();
  checkSharded("v3_sharded_start");
}

// 404 and 403 mean "not stored": the voxels are the fill value, as if the
// chunk files were deleted.
TEST_F(ZarrHttpTest, ChunksAnswering404Or403AreFill) {
  REQUIRE_PYTHON();
  const fs::path copy = missingChunkCopy();
  ASSERT_NO_FATAL_FAILURE(
      serve({"--status", "/u1_raw_ome/0/1.1.1=404", "--status", "/u1_raw_ome/0/2.2.2=403",
             "--status", "/u1_raw_ome/1/0.1.1=404"}));
  auto withoutChunks = openOrFail(copy.string());
  auto full = openOrFail((fixtures().dir / "u1_raw_ome").string());
  auto remote = openOrFail(urlOf("u1_raw_ome"));
  ASSERT_TRUE(withoutChunks && full && remote);
  ASSERT_NO_FATAL_FAILURE(expectSameSource(*withoutChunks, *remote, "404/403 as fill"));
  // The deleted chunks were not fill already.
  for (int l = 0; l < 2; ++l) {
    auto a = full->readLevel(l, kMaxLevelBytes);
    auto b = withoutChunks->readLevel(l, kMaxLevelBytes);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_FALSE(std::equal(a->bytes().begin(), a->bytes().end(), b->bytes().begin())) << l;
  }
}

// Every failure is one line naming what failed, and none takes long. The
// source uses the default HttpOptions (4 retries, backoff 0.2 s doubled:
// about 3 to 3.75 s of waiting per failure), so the cases run side by side.
TEST_F(ZarrHttpTest, FailuresAreOneLineInBoundedTime) {
  REQUIRE_PYTHON();
  ASSERT_NO_FATAL_FAILURE(
      serve({"--status", "/u1_raw_ome/0/1.1.1=500", "--status", "/f4_gzip/.zattrs=500", "--status",
             "/v3_sharded_end/zarr.json=500", "--status", "/u2_blosc_lz4_slash/0/.zarray=500"}));
  const std::string closed = thinvol::test::closedPortUrl();
  ASSERT_FALSE(closed.empty());
  struct Case {
    std::string what, url, part;  // part: the message contains it
    bool readChunks = false;      // open succeeds, reading level 0 fails
    bool ok = true;
    std::string message = {};
    double seconds = 0;
  };
  std::vector<Case> cases = {
      {"chunk 500", urlOf("u1_raw_ome"), urlOf("u1_raw_ome") + "/0/1.1.1: http 500 after", true},
      {".zattrs 500", urlOf("f4_gzip"), urlOf("f4_gzip") + "/.zattrs: http 500 after"},
      {"zarr.json 500", urlOf("v3_sharded_end"),
       urlOf("v3_sharded_end") + "/zarr.json: http 500 after"},
      {"level .zarray 500", urlOf("u2_blosc_lz4_slash"),
       urlOf("u2_blosc_lz4_slash") + "/0/.zarray: http 500 after"},
      {"not listening", closed + "/u1_raw_ome",
       closed + "/u1_raw_ome/zarr.json: connection refused"},
  };
  std::vector<std::thread> threads;
  for (Case& c : cases)
    threads.emplace_back([&c] {
      const Clock::time_point t0 = Clock::now();
      auto s = thinvol::openVolumeSource(c.url);
      if (!s.ok()) {
        c.ok = false;
        c.message = c.readChunks ? "open failed: " + s.error().message() : s.error().message();
      } else if (c.readChunks) {
        auto v = (*s)->readLevel(0, kMaxLevelBytes);
        c.ok = v.ok();
        if (!v.ok()) c.message = v.error().message();
      }
      c.seconds = secondsSince(t0);
    });
  for (auto& t : threads) t.join();
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    EXPECT_FALSE(c.ok);
    EXPECT_NE(c.message.find(c.part), std::string::npos) << c.message;
    EXPECT_EQ(c.message.find('\n'), std::string::npos) << c.message;
    EXPECT_LT(c.seconds, 6.0);
    std::printf("[ figures  ] %s: %.2f s: %s\n", c.what.c_str(), c.seconds, c.message.c_str());
  }
  // Retried, not failed at the first 500.
  EXPECT_GT(server_.requestsFor("/u1_raw_ome/0/1.1.1"), 1u);
  EXPECT_GT(server_.requestsFor("/f4_gzip/.zattrs"), 1u);
}

// A bare v2 array of 4 x 4 x 4 chunks (uncompressed, written here), served
// with 0.2 s per request: one readLevel must keep 16 requests in flight.
// Opening a pyramid over a slow server: every level's metadata in one
// parallel fetch, each object asked for once.
TEST_F(ZarrHttpTest, LevelMetadataIsFetchedOnceAndInParallel) {
  REQUIRE_PYTHON();
  ASSERT_NO_FATAL_FAILURE(serve({"--slow", "0.5"}));
  const std::string name = "u1_raw_ome";
  const Clock::time_point t0 = Clock::now();
  auto remote = openOrFail(urlOf(name));
  const double seconds = secondsSince(t0);
  ASSERT_TRUE(remote);
  ASSERT_GE(remote->levelCount(), 2);
  std::map<std::string, int> perPath;
  for (const auto& e : server_.requestLog()) ++perPath[e["path"].get<std::string>()];
  for (const auto& [path, n] : perPath) EXPECT_EQ(n, 1) << path;
  // Root: zarr.json (absent), .zarray (absent), .zattrs; then the levels
  // together: 4 rounds of 0.5 s (2 s), not 3 + 2 per level (3.5 s).
  const double rounds = 3.0 + 1.0;
  EXPECT_LT(seconds, 0.5 * (rounds + 1.5)) << seconds << " s for " << remote->levelCount()
                                            << " levels";
  std::printf("[ figures  ] open of %d levels, server delay 0.5 s: %.2f s, %zu requests\n",
              remote->levelCount(), seconds, perPath.size());
}

TEST_F(ZarrHttpTest, ChunksAreReadInParallel) {
  const fs::path dir =
      fs::temp_directory_path() / ("thinvol-zarr-http-parallel-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};
  const fs::path array = dir / "many_chunks";
  fs::create_directories(array);
  constexpr int kChunk = 4, kChunks = 4, kSize = kChunk * kChunks;
  const nlohmann::json zarray = {{"zarr_format", 2},
                                 {"shape", {kSize, kSize, kSize}},
                                 {"chunks", {kChunk, kChunk, kChunk}},
                                 {"dtype", "|u1"},
                                 {"compressor", nullptr},
                                 {"fill_value", 0},
                                 {"order", "C"},
                                 {"filters", nullptr}};
  writeAll(array / ".zarray", zarray.dump());
  auto value = [](int x, int y, int z) { return char((x + 3 * y + 7 * z) % 251 + 1); };
  for (int cz = 0; cz < kChunks; ++cz)
    for (int cy = 0; cy < kChunks; ++cy)
      for (int cx = 0; cx < kChunks; ++cx) {
        std::string chunk;
        for (int z = 0; z < kChunk; ++z)
          for (int y = 0; y < kChunk; ++y)
            for (int x = 0; x < kChunk; ++x)
              chunk += value(cx * kChunk + x, cy * kChunk + y, cz * kChunk + z);
        writeAll(array / (std::to_string(cz) + "." + std::to_string(cy) + "." + std::to_string(cx)),
                 chunk);
      }
  ASSERT_NO_FATAL_FAILURE(serve({"--slow", "0.2"}, dir));
  auto local = openOrFail(array.string());
  auto remote = openOrFail(urlOf("many_chunks"));
  ASSERT_TRUE(local && remote);
  ASSERT_EQ(remote->level(0).chunkCount(), glm::ivec3(kChunks));
  const std::size_t metadataRequests = server_.requestLog().size();
  // A bare v2 array's metadata: .zarray once (and the absent zarr.json once).
  EXPECT_EQ(server_.requestsFor("/many_chunks/.zarray"), 1u);
  EXPECT_EQ(server_.requestsFor("/many_chunks/zarr.json"), 1u);

  const Clock::time_point t0 = Clock::now();
  auto v = remote->readLevel(0, kMaxLevelBytes);
  const double seconds = secondsSince(t0);
  ASSERT_TRUE(v.ok()) << v.error().message();
  auto expected = local->readLevel(0, kMaxLevelBytes);
  ASSERT_TRUE(expected.ok()) << expected.error().message();
  ASSERT_NO_FATAL_FAILURE(expectSameVoxels(*expected, *v, "many_chunks"));
  for (int z = 0; z < kSize; ++z)
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x)
        ASSERT_EQ(v->voxel(x, y, z), double(static_cast<unsigned char>(value(x, y, z))))
            << x << "," << y << "," << z;

  const auto log = server_.requestLog();
  std::vector<nlohmann::json> reads(log.begin() + std::ptrdiff_t(metadataRequests), log.end());
  std::set<std::string> paths;
  for (const auto& e : reads) paths.insert(e["path"].get<std::string>());
  const std::size_t concurrency = maxConcurrency(reads);
  EXPECT_EQ(reads.size(), 64u);
  EXPECT_EQ(paths.size(), 64u);  // every chunk exactly once
  EXPECT_GE(concurrency, 16u);
  EXPECT_LT(seconds, 3.0);  // one at a time: 64 x 0.2 s = 12.8 s
  std::printf(
      "[ figures  ] readLevel of 64 chunks, server delay 0.2 s: %.2f s, max concurrency %zu\n",
      seconds, concurrency);
  server_.stop();  // before its folder goes
}

}  // namespace
