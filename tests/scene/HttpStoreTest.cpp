// HttpStore against a local test server (http_test_server.py, beside this
// file) started per test on 127.0.0.1: byte-exact answers for whole objects,
// ranges and suffixes; absent objects; which failures are retried and which
// fail at once (counted in the server's request log); the bounds (maxBytes,
// timeouts, stalls) holding against a hostile or slow server; many requests
// really in flight; concurrent callers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "HttpTestServer.hpp"
#include "TempDir.hpp"
#include "scene/ByteStore.hpp"

namespace fs = std::filesystem;
using thinvol::Blob;
using thinvol::ByteRequest;
using thinvol::ByteStore;
using thinvol::ErrorCode;
using thinvol::HttpOptions;
using thinvol::Result;
using Bytes = std::vector<std::byte>;
using Clock = std::chrono::steady_clock;

namespace {

using thinvol::test::secondsSince;

Bytes pattern(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  Bytes b(n);
  for (auto& x : b) x = std::byte(rng() & 0xff);
  return b;
}

Bytes slice(const Bytes& b, std::size_t offset, std::size_t length) {
  return Bytes(b.begin() + std::ptrdiff_t(offset), b.begin() + std::ptrdiff_t(offset + length));
}

ByteRequest whole(std::string key, std::uint64_t maxBytes = std::uint64_t(1) << 30) {
  ByteRequest r;
  r.key = std::move(key);
  r.maxBytes = maxBytes;
  return r;
}

ByteRequest range(std::string key, std::uint64_t offset, std::uint64_t length,
                  std::uint64_t maxBytes = std::uint64_t(1) << 30) {
  ByteRequest r = whole(std::move(key), maxBytes);
  r.offset = offset;
  r.length = length;
  return r;
}

ByteRequest suffix(std::string key, std::uint64_t length,
                   std::uint64_t maxBytes = std::uint64_t(1) << 30) {
  ByteRequest r = range(std::move(key), 0, length, maxBytes);
  r.suffix = true;
  return r;
}

// Quick retries so the failure tests take milliseconds.
HttpOptions fastOptions() {
  HttpOptions o;
  o.retries = 4;
  o.backoffSeconds = 0.01;
  o.connectTimeoutSeconds = 2;
  o.timeoutSeconds = 5;
  o.stallSeconds = 5;
  return o;
}

std::string errorOf(const Result<Blob>& r) {
  return r.ok() ? "(ok)" : r.error().message();
}

class HttpStoreTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { thinvol::test::bypassProxyForLoopback(); }

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("thinvol-http-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "files" / "k");
    fs::create_directories(dir_ / "files" / "dir");
    big_ = pattern(100000, 1);
    writeFile("a.bin", big_);
    writeFile("empty.bin", {});
    writeFile("dir/x y.bin", pattern(300, 2));
    for (int i = 0; i < 64; ++i) writeFile("k/" + std::to_string(i), pattern(1000 + i, 100 + i));
  }

  void TearDown() override {
    stopServer();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  void writeFile(const std::string& key, const Bytes& bytes) {
    std::ofstream out(dir_ / "files" / key, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  }

  Bytes fileBytes(const std::string& key) const {
    std::ifstream in(dir_ / "files" / key, std::ios::binary);
    std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto* p = reinterpret_cast<const std::byte*>(s.data());
    return Bytes(p, p + s.size());
  }

  // Starts the server with these flags (a fresh log); url_ is its root.
  void startServer(const std::vector<std::string>& flags = {}) {
    url_ = server_.start(dir_ / "files", flags);
    ASSERT_FALSE(url_.empty()) << server_.error();
  }

  void stopServer() { server_.stop(); }

  std::vector<nlohmann::json> requestLog() const { return server_.requestLog(); }

  std::size_t requestsFor(const std::string& path) const { return server_.requestsFor(path); }

  std::unique_ptr<ByteStore> open(const HttpOptions& options = fastOptions(),
                                  const std::string& suffix = "") {
    auto store = thinvol::openHttpStore(url_ + suffix, options);
    EXPECT_TRUE(store.ok()) << store.error().message();
    return store.ok() ? std::move(store.value()) : nullptr;
  }

  // One fetch of key through a fresh store: its result and how long it took.
  std::pair<Result<Blob>, double> timedFetch(const HttpOptions& options, const std::string& key) {
    auto store = open(options);
    if (!store) return {Result<Blob>(thinvol::Error{ErrorCode::Io, url_, "no store"}), 0.0};
    Clock::time_point t0 = Clock::now();
    auto r = store->fetchOne(whole(key));
    return {std::move(r), secondsSince(t0)};
  }

  fs::path dir_;
  Bytes big_;
  thinvol::test::HttpTestServer server_;
  std::string url_;
};

void expectBytes(const Result<Blob>& r, const Bytes& expected, const std::string& what) {
  ASSERT_TRUE(r.ok()) << what << ": " << r.error().message();
  ASSERT_TRUE(r.value().has_value()) << what << ": absent";
  EXPECT_TRUE(*r.value() == expected)
      << what << ": " << r.value()->size() << " bytes, expected " << expected.size();
}

void expectError(const Result<Blob>& r, const std::string& part) {
  ASSERT_FALSE(r.ok()) << "expected an error containing '" << part << "'";
  EXPECT_EQ(r.error().code, ErrorCode::Io);
  EXPECT_NE(r.error().message().find(part), std::string::npos) << r.error().message();
  EXPECT_EQ(r.error().message().find('\n'), std::string::npos) << r.error().message();
}

TEST_F(HttpStoreTest, WholeRangeAndSuffixEqualTheFile) {
  ASSERT_NO_FATAL_FAILURE(startServer());
  auto store = open();
  ASSERT_TRUE(store);
  std::vector<ByteRequest> req = {
      whole("a.bin"),       range("a.bin", 1000, 5000),  suffix("a.bin", 777),
      whole("empty.bin"),   range("a.bin", 99000, 1000), range("a.bin", 99500, ByteRequest::kWhole),
      range("a.bin", 0, 1), suffix("a.bin", 100000)};
  auto r = store->fetch(req);
  ASSERT_EQ(r.size(), req.size());
  expectBytes(r[0], big_, "whole");
  expectBytes(r[1], slice(big_, 1000, 5000), "range");
  expectBytes(r[2], slice(big_, 100000 - 777, 777), "suffix");
  expectBytes(r[3], {}, "empty object");
  expectBytes(r[4], slice(big_, 99000, 1000), "range to the end");
  expectBytes(r[5], slice(big_, 99500, 500), "open range");
  expectBytes(r[6], slice(big_, 0, 1), "one byte");
  expectBytes(r[7], big_, "suffix of the whole size");
  std::multiset<std::string> ranges;
  for (const auto& e : requestLog())
    if (!e["range"].is_null()) ranges.insert(e["range"].get<std::string>());
  EXPECT_EQ(ranges.count("bytes=1000-5999"), 1u);
  EXPECT_EQ(ranges.count("bytes=-777"), 1u);
  EXPECT_EQ(ranges.count("bytes=99500-"), 1u);
  EXPECT_EQ(requestLog().size(), req.size());  // each exactly once
}

TEST_F(HttpStoreTest, MissingAndForbiddenAreAbsent) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--status", "/secret.bin=403"}));
  auto store = open();
  ASSERT_TRUE(store);
  std::vector<ByteRequest> req = {whole("nope"),        range("nope/0/1", 10, 10),
                                  suffix("nope", 8),    whole("secret.bin"),
                                  range("a.bin", 5, 0), range("nope", 5, 0)};
  auto r = store->fetch(req);
  for (std::size_t i : {0, 1, 2, 3, 5}) {
    ASSERT_TRUE(r[i].ok()) << i << ": " << r[i].error().message();
    EXPECT_FALSE(r[i].value().has_value()) << i;
  }
  expectBytes(r[4], {}, "zero-length range of an existing object");
  EXPECT_EQ(requestLog().size(), req.size());  // absent is not retried
}

TEST_F(HttpStoreTest, UnauthorizedFailsAtOnce) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--status", "/a.bin=401"}));
  auto store = open();
  ASSERT_TRUE(store);
  auto r = store->fetchOne(whole("a.bin"));
  expectError(r, "http 401");
  EXPECT_EQ(r.error().where, url_ + "/a.bin");
  EXPECT_EQ(requestsFor("/a.bin"), 1u);
}

TEST_F(HttpStoreTest, ServerErrorsAreRetried) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--fail-first", "2"}));
  auto store = open();
  ASSERT_TRUE(store);
  expectBytes(store->fetchOne(whole("a.bin")), big_, "whole after two 500s");
  EXPECT_EQ(requestsFor("/a.bin"), 3u);
  expectBytes(store->fetchOne(suffix("dir/x y.bin", 10)), slice(fileBytes("dir/x y.bin"), 290, 10),
              "suffix after two 500s");
  EXPECT_EQ(requestsFor("/dir/x%20y.bin"), 3u);
}

TEST_F(HttpStoreTest, PersistentServerErrorFailsNamingTheUrl) {
  ASSERT_NO_FATAL_FAILURE(
      startServer({"--status", "/a.bin=500", "--status", "/k/1=503", "--status", "/k/2=429"}));
  HttpOptions o = fastOptions();
  o.retries = 2;
  auto store = open(o);
  ASSERT_TRUE(store);
  auto r = store->fetch(std::vector{whole("a.bin"), range("k/1", 0, 10), whole("k/2")});
  expectError(r[0], "http 500 after 3 tries");
  EXPECT_EQ(r[0].error().message(), url_ + "/a.bin: http 500 after 3 tries");
  expectError(r[1], url_ + "/k/1: http 503 after 3 tries");
  EXPECT_EQ(requestsFor("/a.bin"), 3u);
  EXPECT_EQ(requestsFor("/k/1"), 3u);
  expectError(r[2], url_ + "/k/2: http 429 after 3 tries");  // "too many requests": come back later
}

TEST_F(HttpStoreTest, DroppedConnectionsAreRetried) {
  for (const char* mode : {"body", "nothing", "reset"}) {
    SCOPED_TRACE(mode);
    ASSERT_NO_FATAL_FAILURE(startServer({"--drop-first", "2", "--drop-mode", mode}));
    auto store = open();
    ASSERT_TRUE(store);
    auto r = store->fetch(std::vector{whole("a.bin"), range("k/3", 100, 200)});
    expectBytes(r[0], big_, std::string("whole, dropped ") + mode);
    expectBytes(r[1], slice(fileBytes("k/3"), 100, 200), std::string("range, dropped ") + mode);
    // libcurl itself may retry once when a reused connection dies unanswered.
    EXPECT_GE(requestsFor("/a.bin"), 3u);
    EXPECT_LE(requestsFor("/a.bin"), 5u);
  }
}

TEST_F(HttpStoreTest, PersistentDropsFailAfterTheRetries) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--drop-first", "1000", "--drop-mode", "body"}));
  HttpOptions o = fastOptions();
  o.retries = 1;
  auto store = open(o);
  ASSERT_TRUE(store);
  auto r = store->fetchOne(whole("a.bin"));
  expectError(r, "truncated body after 2 tries");
  EXPECT_EQ(requestsFor("/a.bin"), 2u);

  ASSERT_NO_FATAL_FAILURE(startServer({"--drop-first", "1000", "--drop-mode", "reset"}));
  store = open(o);
  ASSERT_TRUE(store);
  r = store->fetchOne(whole("a.bin"));
  expectError(r, "after 2 tries");
  EXPECT_NE(r.error().what.find("connection dropped"), std::string::npos) << r.error().what;
}

TEST_F(HttpStoreTest, SlowServerTimesOut) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--slow", "5"}));
  HttpOptions o = fastOptions();
  o.retries = 1;
  o.timeoutSeconds = 0.3;
  const auto [r, seconds] = timedFetch(o, "a.bin");
  expectError(r, "timed out after 2 tries");
  EXPECT_LT(seconds, 3.0);
  EXPECT_GE(seconds, 0.6);
}

TEST_F(HttpStoreTest, StalledBodyTimesOut) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--stall", "10"}));
  HttpOptions o = fastOptions();
  o.retries = 0;
  o.timeoutSeconds = 30;
  o.stallSeconds = 1;
  const auto [r, seconds] = timedFetch(o, "a.bin");
  expectError(r, "timed out (less than 1 byte/s for 1 s)");
  EXPECT_LT(seconds, 4.0);
}

TEST_F(HttpStoreTest, MaxBytesIsEnforced) {
  ASSERT_NO_FATAL_FAILURE(startServer());
  auto store = open();
  ASSERT_TRUE(store);
  auto r = store->fetch(std::vector{whole("a.bin", 1000), range("a.bin", 0, 2000, 1000),
                                    suffix("a.bin", 2000, 1000), whole("a.bin", 100000)});
  expectError(r[0], url_ + "/a.bin: object larger than 1000 bytes");
  expectError(r[1], "larger than the limit of 1000 bytes");
  expectError(r[2], "larger than the limit of 1000 bytes");
  expectBytes(r[3], big_, "exactly maxBytes");
  EXPECT_EQ(requestsFor("/a.bin"), 2u);  // not retried; the ranges never sent
}

TEST_F(HttpStoreTest, MaxBytesHoldsWhenTheServerIgnoresRanges) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--ignore-range"}));
  auto store = open();
  ASSERT_TRUE(store);
  auto r = store->fetch(std::vector{range("a.bin", 10, 100, 1000), range("a.bin", 50000, 100, 1000),
                                    suffix("a.bin", 100, 1000), suffix("a.bin", 100, 100000),
                                    range("a.bin", 99950, 100), whole("a.bin", 1000),
                                    range("a.bin", 99000, 1000, 100000)});
  expectBytes(r[0], slice(big_, 10, 100), "range from a 200");
  expectError(r[1], "object larger than 1000 bytes (the server ignored the range request)");
  expectError(r[2], "object larger than 1000 bytes (the server ignored the range request)");
  expectBytes(r[3], slice(big_, 100000 - 100, 100), "suffix from a 200");
  expectError(r[4], "reaches past the end of the object (100000 bytes)");
  expectError(r[5], "object larger than 1000 bytes");
  expectBytes(r[6], slice(big_, 99000, 1000), "range at the end from a 200");
  EXPECT_EQ(requestsFor("/a.bin"), 7u);
}

TEST_F(HttpStoreTest, MaxBytesHoldsWithoutContentLength) {
  // The body ends when the connection closes: only counting bytes can stop it.
  ASSERT_NO_FATAL_FAILURE(startServer({"--no-length", "--ignore-range"}));
  auto store = open();
  ASSERT_TRUE(store);
  auto r = store->fetch(std::vector{whole("a.bin"), whole("a.bin", 1000), suffix("a.bin", 300),
                                    suffix("a.bin", 300, 1000), range("a.bin", 500, 200)});
  expectBytes(r[0], big_, "whole without a length");
  expectError(r[1], "object larger than 1000 bytes");
  expectBytes(r[2], slice(big_, 100000 - 300, 300), "suffix from a 200 without a length");
  expectError(r[3], "object larger than 1000 bytes (the server ignored the range request)");
  expectBytes(r[4], slice(big_, 500, 200), "range from a 200 without a length");
  EXPECT_EQ(requestsFor("/a.bin"), 5u);
}

TEST_F(HttpStoreTest, WrongRangeFromTheServerFails) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--shift-range"}));
  auto store = open();
  ASSERT_TRUE(store);
  auto r = store->fetchOne(range("a.bin", 100, 10));
  expectError(r, "server sent bytes 101-110 for range 100-109");
  EXPECT_EQ(requestsFor("/a.bin"), 1u);
}

TEST_F(HttpStoreTest, RangesPastTheEndFail) {
  ASSERT_NO_FATAL_FAILURE(startServer());
  auto store = open();
  ASSERT_TRUE(store);
  auto r = store->fetch(std::vector{range("a.bin", 99990, 100), range("a.bin", 200000, 10),
                                    suffix("a.bin", 100001), range("empty.bin", 0, 1),
                                    range("a.bin", 100001, 0)});
  expectError(r[0], "range [99990, 100090) reaches past the end of the object (100000 bytes)");
  expectError(r[1], "reaches past the end of the object (100000 bytes)");
  expectError(r[2], "suffix of 100001 bytes reaches past the end of the object (100000 bytes)");
  expectError(r[3], "reaches past the end of the object");
  expectError(r[4], "reaches past the end of the object (100000 bytes)");
  EXPECT_EQ(requestLog().size(), 5u);  // none retried
}

TEST_F(HttpStoreTest, SixteenRequestsInFlight) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--slow", "0.3"}));
  auto store = open();
  ASSERT_TRUE(store);
  std::vector<ByteRequest> req;
  for (int i = 0; i < 64; ++i) req.push_back(whole("k/" + std::to_string(i)));
  Clock::time_point t0 = Clock::now();
  auto r = store->fetch(req);
  double seconds = secondsSince(t0);
  for (int i = 0; i < 64; ++i)
    expectBytes(r[std::size_t(i)], fileBytes("k/" + std::to_string(i)), req[std::size_t(i)].key);
  auto log = requestLog();
  std::map<std::string, int> perPath;
  int maxConcurrent = 0;
  for (const auto& e : log) {
    ++perPath[e["path"].get<std::string>()];
    maxConcurrent = std::max(maxConcurrent, e["concurrent"].get<int>());
  }
  EXPECT_EQ(log.size(), 64u);
  EXPECT_EQ(perPath.size(), 64u);  // every key exactly once
  EXPECT_EQ(maxConcurrent, 16);    // as many as allowed, and no more
  EXPECT_LT(seconds, 3.0);         // one at a time would take 64 x 0.3 s = 19.2 s
  std::printf("[ figures  ] 64 keys, server delay 0.3 s: %.2f s, max concurrency %d\n", seconds,
              maxConcurrent);
}

TEST_F(HttpStoreTest, MaxInFlightBoundsConcurrency) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--slow", "0.1"}));
  HttpOptions o = fastOptions();
  o.maxInFlight = 4;
  auto store = open(o);
  ASSERT_TRUE(store);
  std::vector<ByteRequest> req;
  for (int i = 0; i < 16; ++i) req.push_back(range("k/" + std::to_string(i), 1, 10));
  auto r = store->fetch(req);
  for (int i = 0; i < 16; ++i)
    expectBytes(r[std::size_t(i)], slice(fileBytes("k/" + std::to_string(i)), 1, 10),
                req[std::size_t(i)].key);
  int maxConcurrent = 0;
  for (const auto& e : requestLog())
    maxConcurrent = std::max(maxConcurrent, e["concurrent"].get<int>());
  EXPECT_EQ(maxConcurrent, 4);
}

TEST_F(HttpStoreTest, ConnectionsAreReusedAcrossCalls) {
  ASSERT_NO_FATAL_FAILURE(startServer());
  HttpOptions o = fastOptions();
  auto store = open(o);
  ASSERT_TRUE(store);
  for (int i = 0; i < 8; ++i)
    expectBytes(store->fetchOne(whole("k/" + std::to_string(i))),
                fileBytes("k/" + std::to_string(i)), "sequential");
  auto missing = store->fetchOne(whole("nope"));  // a 404 keeps the connection
  ASSERT_TRUE(missing.ok()) << missing.error().message();
  EXPECT_FALSE(missing.value().has_value());
  expectBytes(store->fetchOne(whole("k/9")), fileBytes("k/9"), "after a 404");
  std::set<int> peers;
  for (const auto& e : requestLog()) peers.insert(e["peer"].get<int>());
  EXPECT_EQ(peers.size(), 1u) << "one keep-alive connection for sequential fetches";
}

TEST_F(HttpStoreTest, ConcurrentCallersGetTheirOwnAnswers) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--slow", "0.1"}));
  auto store = open();
  ASSERT_TRUE(store);
  std::vector<std::string> failures(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int round = 0; round < 3; ++round) {
        std::vector<ByteRequest> req;
        for (int i = 0; i < 16; ++i) {
          std::string key = "k/" + std::to_string(t * 16 + i);
          req.push_back(i % 2 ? whole(key) : range(key, std::uint64_t(t + i), 100));
        }
        req.push_back(suffix("a.bin", std::uint64_t(1000 * (t + 1))));
        auto r = store->fetch(req);
        for (std::size_t i = 0; i < req.size(); ++i) {
          Bytes file = fileBytes(req[i].key);
          Bytes expected = req[i].suffix ? slice(file, file.size() - req[i].length, req[i].length)
                           : req[i].length == ByteRequest::kWhole
                               ? file
                               : slice(file, req[i].offset, req[i].length);
          if (!r[i].ok() || !r[i].value() || *r[i].value() != expected)
            failures[std::size_t(t)] += req[i].key + ": " + errorOf(r[i]) + "; ";
        }
      }
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(failures[std::size_t(t)], "") << "thread " << t;
  auto log = requestLog();
  EXPECT_EQ(log.size(), 4u * 3u * 17u);
  int maxConcurrent = 0;
  for (const auto& e : log) maxConcurrent = std::max(maxConcurrent, e["concurrent"].get<int>());
  EXPECT_GT(maxConcurrent, 16) << "the callers' fetches overlapped, none waited for another";
}

TEST_F(HttpStoreTest, ClosedPortFailsWithoutHanging) {
  // A port that was free a moment ago: nothing listens there.
  url_ = thinvol::test::closedPortUrl();
  ASSERT_FALSE(url_.empty());
  HttpOptions o = fastOptions();
  o.retries = 1;
  auto store = open(o);
  ASSERT_TRUE(store);
  Clock::time_point t0 = Clock::now();
  auto r = store->fetchOne(whole("a.bin"));
  expectError(r, url_ + "/a.bin: connection refused after 2 tries");
  EXPECT_LT(secondsSince(t0), 2.0);
}

TEST_F(HttpStoreTest, RedirectsAreFollowed) {
  ASSERT_NO_FATAL_FAILURE(startServer({"--redirect", "/r/"}));
  auto store = open(fastOptions(), "/r");
  ASSERT_TRUE(store);
  auto r = store->fetch(std::vector{whole("a.bin"), range("k/5", 10, 20)});
  expectBytes(r[0], big_, "whole through a redirect");
  expectBytes(r[1], slice(fileBytes("k/5"), 10, 20), "range through a redirect");
  EXPECT_EQ(requestsFor("/r/a.bin"), 1u);
  EXPECT_EQ(requestsFor("/a.bin"), 1u);
}

TEST_F(HttpStoreTest, KeysAreEncodedAfterOneSlash) {
  ASSERT_NO_FATAL_FAILURE(startServer());
  auto plain = open(fastOptions());
  auto slashed = open(fastOptions(), "/");
  ASSERT_TRUE(plain && slashed);
  EXPECT_EQ(plain->describe("dir/x y.bin"), url_ + "/dir/x%20y.bin");
  EXPECT_EQ(slashed->describe("dir/x y.bin"), url_ + "/dir/x%20y.bin");
  EXPECT_EQ(plain->describe("a+b?c#d%"), url_ + "/a%2Bb%3Fc%23d%25");
  EXPECT_EQ(plain->describe(".zarray"), url_ + "/.zarray");
  Bytes file = fileBytes("dir/x y.bin");
  expectBytes(plain->fetchOne(whole("dir/x y.bin")), file, "plain prefix");
  expectBytes(slashed->fetchOne(whole("dir/x y.bin")), file, "prefix with a slash");
  EXPECT_EQ(requestsFor("/dir/x%20y.bin"), 2u);
}

TEST(HttpStoreOpen, RejectsJunkWithoutContactingAnyone) {
  for (const char* junk : {"", "ftp://example.com/x", "http://", "http://exa mple.com/x",
                           "http://127.0.0.1:99999/x", "not a url", "https://[::1/x"}) {
    auto store = thinvol::openHttpStore(junk);
    ASSERT_FALSE(store.ok()) << junk;
    EXPECT_EQ(store.error().code, ErrorCode::BadInput) << junk;
    EXPECT_EQ(store.error().message().find('\n'), std::string::npos) << store.error().message();
  }
  HttpOptions bad;
  bad.maxInFlight = 0;
  EXPECT_FALSE(thinvol::openHttpStore("http://127.0.0.1:1/x", bad).ok());
  // Valid syntax is enough: nothing listens on port 1.
  EXPECT_TRUE(thinvol::openHttpStore("http://127.0.0.1:1/x").ok());
  EXPECT_TRUE(thinvol::openHttpStore("HTTPS://example.com/data.zarr/").ok());
  auto secret = thinvol::openHttpStore("https://user:pw@example.com/data.zarr?token=1");
  ASSERT_TRUE(secret.ok());
  EXPECT_EQ(secret.value()->describe("0/1"), "https://user:***@example.com/data.zarr/0/1");
}

TEST(HttpStoreOpen, RecognisesHttpUrls) {
  EXPECT_TRUE(thinvol::isHttpUrl("http://a/b"));
  EXPECT_TRUE(thinvol::isHttpUrl("https://a/b"));
  EXPECT_TRUE(thinvol::isHttpUrl("HTTPS://a/b"));
  EXPECT_FALSE(thinvol::isHttpUrl("/data/http://x"));
  EXPECT_FALSE(thinvol::isHttpUrl("s3://bucket/x"));
  EXPECT_FALSE(thinvol::isHttpUrl("http:/x"));
}

}  // namespace
