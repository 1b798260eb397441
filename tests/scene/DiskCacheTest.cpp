// The disk cache of http(s) stores (`--cache-dir`, openDiskCache): a second
// source over the same cache reads every level without asking the server
// again, also once the server is gone; absent chunks are cached as absent;
// a damaged cache file is fetched again and the voxels stay right; the
// folder stays within its size limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "HttpTestServer.hpp"
#include "TempDir.hpp"
#include "ZarrFixtures.hpp"
#include "scene/VolumeSource.hpp"

namespace fs = std::filesystem;

namespace thinvol::test {
namespace {

constexpr std::uint64_t kMaxLevelBytes = std::uint64_t(1) << 30;

std::uint64_t folderBytes(const fs::path& dir, std::size_t* files = nullptr) {
  std::uint64_t n = 0;
  std::size_t count = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) {
      n += e.file_size();
      ++count;
    }
  if (files) *files = count;
  return n;
}

class DiskCacheTest : public TempDirTest {
 protected:
  DiskCacheTest() : TempDirTest("thinvol-disk-cache") {}
  static void SetUpTestSuite() { bypassProxyForLoopback(); }
  void SetUp() override {
    TempDirTest::SetUp();
    if (!fixtures().python) GTEST_SKIP() << "no python3-zarr fixtures";
    url_ = server_.start(fixtures().dir);
    ASSERT_FALSE(url_.empty()) << server_.error();
  }
  std::unique_ptr<VolumeSource> open(const std::string& name, std::uint64_t limit) {
    SourceOptions o;
    o.cacheDir = cacheDir().string();
    o.cacheDirBytes = limit;
    auto s = openVolumeSource(url_ + "/" + name, o);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message());
    return s.ok() ? std::move(s).value() : nullptr;
  }
  static std::vector<Volume> levels(VolumeSource& s) {
    std::vector<Volume> out;
    for (int l = 0; l < s.levelCount(); ++l) {
      auto v = s.readLevel(l, kMaxLevelBytes);
      EXPECT_TRUE(v.ok()) << v.error().message();
      if (v.ok()) out.push_back(std::move(*v));
    }
    return out;
  }
  static void expectSame(const std::vector<Volume>& a, const std::vector<Volume>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t l = 0; l < a.size(); ++l) {
      ASSERT_EQ(a[l].dims(), b[l].dims());
      EXPECT_TRUE(std::equal(a[l].bytes().begin(), a[l].bytes().end(), b[l].bytes().begin()))
          << "level " << l;
    }
  }

  fs::path cacheDir() const { return path("cache"); }

  HttpTestServer server_;
  std::string url_;
};

TEST_F(DiskCacheTest, SecondSourceReadsFromTheCacheAlsoWithoutTheServer) {
  const std::string name = "i2_zstd_missing_fill";  // has missing chunks (fill -7)
  auto local = openVolumeSource((fixtures().dir / name).string());
  ASSERT_TRUE(local.ok());
  const std::vector<Volume> truth = levels(**local);
  auto first = open(name, std::uint64_t(1) << 30);
  ASSERT_TRUE(first);
  expectSame(truth, levels(*first));
  const std::size_t asked = server_.requestLog().size();
  ASSERT_GT(asked, 0u);
  std::size_t files = 0;
  EXPECT_GT(folderBytes(cacheDir(), &files), 0u);
  EXPECT_GT(files, 2u);
  auto second = open(name, std::uint64_t(1) << 30);
  ASSERT_TRUE(second);
  expectSame(truth, levels(*second));
  EXPECT_EQ(server_.requestLog().size(), asked) << "the second source asked the server again";
  server_.stop();
  auto third = open(name, std::uint64_t(1) << 30);
  ASSERT_TRUE(third);
  expectSame(truth, levels(*third));
}

TEST_F(DiskCacheTest, DamagedFileIsFetchedAgain) {
  const std::string name = "u1_raw_ome";
  auto local = openVolumeSource((fixtures().dir / name).string());
  ASSERT_TRUE(local.ok());
  const std::vector<Volume> truth = levels(**local);
  auto first = open(name, std::uint64_t(1) << 30);
  ASSERT_TRUE(first);
  (void)levels(*first);
  const std::size_t asked = server_.requestLog().size();
  // Flip a byte in the middle of the largest cached file, truncate another.
  std::vector<fs::path> paths;
  for (const auto& e : fs::directory_iterator(cacheDir())) paths.push_back(e.path());
  std::sort(paths.begin(), paths.end(),
            [](const fs::path& a, const fs::path& b) { return fs::file_size(a) > fs::file_size(b); });
  ASSERT_GE(paths.size(), 2u);
  {
    std::fstream f(paths[0], std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(std::streamoff(fs::file_size(paths[0]) / 2));
    char c = 0;
    f.read(&c, 1);
    c = char(c ^ 0x5a);
    f.seekp(std::streamoff(fs::file_size(paths[0]) / 2));
    f.write(&c, 1);
  }
  fs::resize_file(paths[1], fs::file_size(paths[1]) - 1);
  auto second = open(name, std::uint64_t(1) << 30);
  ASSERT_TRUE(second);
  expectSame(truth, levels(*second));
  EXPECT_EQ(server_.requestLog().size(), asked + 2) << "the two damaged answers fetched again";
}

TEST_F(DiskCacheTest, FolderStaysWithinItsLimit) {
  const std::string name = "u1_raw_ome";
  auto unlimited = open(name, std::uint64_t(1) << 30);
  ASSERT_TRUE(unlimited);
  (void)levels(*unlimited);
  const std::uint64_t all = folderBytes(cacheDir());
  fs::remove_all(cacheDir());
  const std::uint64_t limit = all / 3;
  auto limited = open(name, limit);
  ASSERT_TRUE(limited);
  auto local = openVolumeSource((fixtures().dir / name).string());
  ASSERT_TRUE(local.ok());
  expectSame(levels(**local), levels(*limited));
  EXPECT_LE(folderBytes(cacheDir()), limit);
  EXPECT_GT(folderBytes(cacheDir()), 0u);
}

TEST_F(DiskCacheTest, UnwritableFolderIsOneError) {
  SourceOptions o;
  o.cacheDir = "/proc/thinvol-cache";  // cannot be created
  auto s = openVolumeSource(url_ + "/u1_raw_ome", o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message().find("/proc/thinvol-cache"), std::string::npos)
      << s.error().message();
}

}  // namespace
}  // namespace thinvol::test
