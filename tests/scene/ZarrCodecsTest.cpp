// The Zarr bytes codecs: round trips for every codec and blosc setting, clean
// one-line errors for truncated, garbled, wrong-size and wrong-checksum
// input, bounded allocation whatever a header declares, and byte-for-byte
// interoperability with Python's numcodecs (Debian's python3-numcodecs).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <random>
#include <sstream>
#include <string>
#include <vector>

// ZarrCodecs is private to scene; the test is scene's own.
#include "../../scene/src/ZarrCodecs.hpp"

namespace fs = std::filesystem;
using thinvol::zarr::BloscShuffle;
using thinvol::zarr::BytesCodec;
using Kind = BytesCodec::Kind;
using Bytes = std::vector<std::byte>;

// The largest single operator-new request while armed, to show that decoding
// never allocates what a hostile header declares.
namespace {
std::atomic<bool> gArmed{false};
std::atomic<std::size_t> gLargest{0};
}  // namespace

// GCC sees malloc/free behind new/delete once these are inlined and warns.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (gArmed.load(std::memory_order_relaxed)) {
    std::size_t prev = gLargest.load(std::memory_order_relaxed);
    while (n > prev && !gLargest.compare_exchange_weak(prev, n)) {
    }
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// The nothrow form too (std::stable_sort's buffer): every form whose memory
// the delete above frees must come from malloc (ASan checks the pairs).
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return ::operator new(n);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop

namespace {

struct AllocationProbe {
  AllocationProbe() {
    gLargest = 0;
    gArmed = true;
  }
  ~AllocationProbe() { gArmed = false; }
  std::size_t largest() const { return gLargest.load(); }
};

Bytes randomBytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  Bytes b(n);
  for (auto& x : b) x = std::byte(rng() & 0xFFu);
  return b;
}

// Smooth 16-bit values with a little noise: what a CT slab looks like.
Bytes compressibleBytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  Bytes b(n);
  for (std::size_t i = 0; i + 1 < n; i += 2) {
    const unsigned v = 1000u + unsigned((i / 2) % 700) + (rng() & 3u);
    b[i] = std::byte(v & 0xFFu);
    b[i + 1] = std::byte(v >> 8);
  }
  return b;
}

BytesCodec blosc(const std::string& cname, BloscShuffle shuffle, int typesize) {
  BytesCodec c;
  c.kind = Kind::Blosc;
  c.bloscCname = cname;
  c.shuffle = shuffle;
  c.typesize = typesize;
  return c;
}
BytesCodec simple(Kind kind, int level = 3) {
  BytesCodec c;
  c.kind = kind;
  c.level = level;
  return c;
}

std::string describe(const std::vector<BytesCodec>& chain) {
  std::string s;
  for (const auto& c : chain) {
    switch (c.kind) {
      case Kind::Blosc:
        s += "blosc-" + c.bloscCname + "-s" + std::to_string(int(c.shuffle)) + "-t" +
             std::to_string(c.typesize) + " ";
        break;
      case Kind::Zstd:
        s += "zstd ";
        break;
      case Kind::Gzip:
        s += "gzip ";
        break;
      case Kind::Zlib:
        s += "zlib ";
        break;
      case Kind::Crc32c:
        s += "crc32c ";
        break;
    }
  }
  return s;
}

std::vector<std::vector<BytesCodec>> allChains() {
  std::vector<std::vector<BytesCodec>> chains;
  for (const char* cname : {"lz4", "lz4hc", "blosclz", "zstd", "zlib"})
    for (BloscShuffle s : {BloscShuffle::None, BloscShuffle::Byte, BloscShuffle::Bit})
      for (int typesize : {1, 2, 4}) chains.push_back({blosc(cname, s, typesize)});
  for (Kind k : {Kind::Zstd, Kind::Gzip, Kind::Zlib, Kind::Crc32c}) chains.push_back({simple(k)});
  chains.push_back({simple(Kind::Zstd), simple(Kind::Crc32c)});
  chains.push_back({blosc("lz4", BloscShuffle::Byte, 2), simple(Kind::Crc32c)});
  chains.push_back({simple(Kind::Gzip), simple(Kind::Zstd)});
  return chains;
}

// One line, naming where.
void expectOneLineError(const thinvol::Result<Bytes>& r, const std::string& phrase = "") {
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "chunk");
  EXPECT_EQ(r.error().what.find('\n'), std::string::npos) << r.error().what;
  EXPECT_FALSE(r.error().what.empty());
  EXPECT_NE(r.error().what.find(phrase), std::string::npos) << r.error().what;
}

TEST(ZarrCodecs, Crc32cKnownVector) {
  const char* s = "123456789";
  EXPECT_EQ(thinvol::zarr::crc32c(std::as_bytes(std::span(s, 9))), 0xE3069283u);
  EXPECT_EQ(thinvol::zarr::crc32c({}), 0u);
}

TEST(ZarrCodecs, RoundTripsEveryCodecAndShuffle) {
  const std::vector<Bytes> inputs = {randomBytes(70001, 1), compressibleBytes(65536, 2),
                                     compressibleBytes(3, 3), Bytes{}};
  for (const auto& chain : allChains()) {
    for (const Bytes& in : inputs) {
      const Bytes enc = thinvol::zarr::encodeBytes(chain, in);
      auto dec = thinvol::zarr::decodeBytes(chain, enc, in.size(), "chunk");
      ASSERT_TRUE(dec.ok()) << describe(chain) << in.size() << ": " << dec.error().message();
      EXPECT_EQ(*dec, in) << describe(chain) << in.size();
    }
  }
  // Piecewise-constant data (air, paper, ink) does compress: the codec is no memcpy.
  Bytes smooth(65536);
  for (std::size_t i = 0; i < smooth.size(); i += 2) smooth[i] = std::byte((i / 1024) % 5 * 40);
  for (const auto& chain : allChains()) {
    if (chain.front().kind == Kind::Crc32c) continue;
    EXPECT_LT(thinvol::zarr::encodeBytes(chain, smooth).size(), smooth.size() / 2)
        << describe(chain);
  }
}

// Zstd data may be several frames; their sizes add up.
TEST(ZarrCodecs, ZstdConcatenatedFrames) {
  const Bytes a = compressibleBytes(30000, 10), b = randomBytes(12345, 11);
  const std::vector<BytesCodec> zs = {simple(Kind::Zstd)};
  Bytes enc = thinvol::zarr::encodeBytes(zs, a);
  const Bytes encB = thinvol::zarr::encodeBytes(zs, b);
  enc.insert(enc.end(), encB.begin(), encB.end());
  Bytes both = a;
  both.insert(both.end(), b.begin(), b.end());
  auto dec = thinvol::zarr::decodeBytes(zs, enc, both.size(), "chunk");
  ASSERT_TRUE(dec.ok()) << dec.error().message();
  EXPECT_EQ(*dec, both);
  expectOneLineError(thinvol::zarr::decodeBytes(zs, enc, a.size(), "chunk"), "declares");
}

TEST(ZarrCodecs, RejectsTruncatedWrongSizeAndWrongCrc) {
  const Bytes in = compressibleBytes(40000, 5);
  for (const auto& chain : allChains()) {
    SCOPED_TRACE(describe(chain));
    const Bytes enc = thinvol::zarr::encodeBytes(chain, in);
    // Truncated: half, and all but the last byte.
    for (std::size_t keep : {enc.size() / 2, enc.size() - 1, std::size_t(0)})
      expectOneLineError(
          thinvol::zarr::decodeBytes(chain, std::span(enc).first(keep), in.size(), "chunk"));
    // Wrong expected size, smaller and larger.
    expectOneLineError(thinvol::zarr::decodeBytes(chain, enc, in.size() - 2, "chunk"));
    expectOneLineError(thinvol::zarr::decodeBytes(chain, enc, in.size() + 2, "chunk"));
    // Trailing garbage.
    Bytes longer = enc;
    longer.push_back(std::byte{0x5A});
    if (chain.back().kind != Kind::Blosc)  // blosc's header says where it ends
      expectOneLineError(thinvol::zarr::decodeBytes(chain, longer, in.size(), "chunk"));
  }
  const std::vector<BytesCodec> crc = {simple(Kind::Crc32c)};
  Bytes enc = thinvol::zarr::encodeBytes(crc, in);
  enc[100] ^= std::byte{1};
  expectOneLineError(thinvol::zarr::decodeBytes(crc, enc, in.size(), "chunk"), "crc32c");
}

// Random corruption never crashes and never yields a result of the wrong size.
TEST(ZarrCodecs, GarbledInputFailsCleanly) {
  const Bytes in = compressibleBytes(20000, 6);
  std::mt19937 rng(7);
  int errors = 0;
  for (const auto& chain : allChains()) {
    const Bytes enc = thinvol::zarr::encodeBytes(chain, in);
    for (int trial = 0; trial < 20; ++trial) {
      Bytes bad = enc;
      const int flips = 1 + int(rng() % 8);
      for (int f = 0; f < flips; ++f) bad[rng() % bad.size()] ^= std::byte(1u + rng() % 255u);
      auto r = thinvol::zarr::decodeBytes(chain, bad, in.size(), "chunk");
      if (r.ok()) {
        EXPECT_EQ(r->size(), in.size()) << describe(chain);
      } else {
        ++errors;
        expectOneLineError(r);
      }
    }
  }
  EXPECT_GT(errors, 0);
  // A garbled header is always caught.
  for (Kind k : {Kind::Zstd, Kind::Gzip, Kind::Zlib}) {
    const std::vector<BytesCodec> chain = {simple(k)};
    Bytes enc = thinvol::zarr::encodeBytes(chain, in);
    enc[0] ^= std::byte{0xFF};
    expectOneLineError(thinvol::zarr::decodeBytes(chain, enc, in.size(), "chunk"));
  }
}

TEST(ZarrCodecs, HostileSizesAreRefusedBeforeAllocating) {
  const std::size_t expected = 4096;
  // A blosc header declaring 2 GiB (the format's 32-bit maximum).
  Bytes blosc(64, std::byte{0});
  blosc[0] = std::byte{2};     // format version
  blosc[1] = std::byte{1};     // codec version
  blosc[2] = std::byte{0x01};  // byte-shuffled
  blosc[3] = std::byte{1};     // typesize
  const std::uint32_t nbytes = 0x7FFFFFEFu, blocksize = 1u << 16, cbytes = 64;
  std::memcpy(&blosc[4], &nbytes, 4);
  std::memcpy(&blosc[8], &blocksize, 4);
  std::memcpy(&blosc[12], &cbytes, 4);
  // A zstd frame declaring 1 TB (single segment, 8-byte content size, one
  // empty raw block).
  Bytes zstd = {std::byte{0x28}, std::byte{0xB5}, std::byte{0x2F}, std::byte{0xFD},
                std::byte{0xE0}};
  const std::uint64_t tb = std::uint64_t(1) << 40;
  for (int i = 0; i < 8; ++i) zstd.push_back(std::byte((tb >> (8 * i)) & 0xFFu));
  for (std::byte b : {std::byte{0x01}, std::byte{0}, std::byte{0}}) zstd.push_back(b);
  // A gzip "bomb": 64 MiB of zeros.
  const Bytes zeros(std::size_t(64) << 20, std::byte{0});
  const std::vector<BytesCodec> gz = {simple(Kind::Gzip, 9)};
  const Bytes bomb = thinvol::zarr::encodeBytes(gz, zeros);
  const std::vector<BytesCodec> zs = {simple(Kind::Zstd, 3)};
  const Bytes zbomb = thinvol::zarr::encodeBytes(zs, zeros);

  AllocationProbe probe;
  const std::vector<BytesCodec> bl = {simple(Kind::Blosc)};
  expectOneLineError(thinvol::zarr::decodeBytes(bl, blosc, expected, "chunk"), "declares");
  expectOneLineError(thinvol::zarr::decodeBytes(zs, zstd, expected, "chunk"), "declares");
  expectOneLineError(thinvol::zarr::decodeBytes(gz, bomb, expected, "chunk"), "more than");
  expectOneLineError(thinvol::zarr::decodeBytes(zs, zbomb, expected, "chunk"), "declares");
  // As the inner stage of a chain (no exact size known there) too.
  const std::vector<BytesCodec> chain = {simple(Kind::Zlib), simple(Kind::Gzip)};
  expectOneLineError(thinvol::zarr::decodeBytes(chain, bomb, expected, "chunk"), "more than");
  EXPECT_LT(probe.largest(), 2 * expected + 1024);
}

// ---- numcodecs interoperability -----------------------------------------

constexpr const char* kNumcodecsScript = R"PY(
import sys, os
import numpy as np
from numcodecs import Blosc, Zstd, GZip, Zlib
mode, folder = sys.argv[1], sys.argv[2]
raw = open(os.path.join(folder, "input.bin"), "rb").read()
arr = np.frombuffer(raw, dtype="<u2")
codecs = {"zstd": Zstd(level=3), "gzip": GZip(level=5), "zlib": Zlib(level=5)}
for cname in ("lz4", "zstd", "zlib"):
    for shuffle in (0, 1, 2):
        codecs["blosc-%s-%d" % (cname, shuffle)] = Blosc(cname=cname, clevel=5, shuffle=shuffle)
for name, codec in codecs.items():
    if mode == "encode":
        with open(os.path.join(folder, "nc-" + name), "wb") as f:
            f.write(bytes(codec.encode(arr)))
    else:
        enc = open(os.path.join(folder, "ours-" + name), "rb").read()
        with open(os.path.join(folder, "ours-" + name + ".out"), "wb") as f:
            f.write(bytes(codec.decode(enc)))
)PY";

std::vector<std::pair<std::string, std::vector<BytesCodec>>> interopChains() {
  std::vector<std::pair<std::string, std::vector<BytesCodec>>> v = {{"zstd", {simple(Kind::Zstd)}},
                                                                    {"gzip", {simple(Kind::Gzip)}},
                                                                    {"zlib", {simple(Kind::Zlib)}}};
  for (const char* cname : {"lz4", "zstd", "zlib"})
    for (int s = 0; s < 3; ++s)
      v.push_back({std::string("blosc-") + cname + "-" + std::to_string(s),
                   {blosc(cname, BloscShuffle(s), 2)}});
  return v;
}

void writeFile(const fs::path& p, std::span<const std::byte> b) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}
Bytes readFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string s = ss.str();
  const auto* d = reinterpret_cast<const std::byte*>(s.data());
  return Bytes(d, d + s.size());
}

TEST(ZarrCodecs, InteroperatesWithNumcodecs) {
  if (std::system("/usr/bin/python3 -c 'import numcodecs, numpy' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 with numcodecs and numpy is missing";
  const fs::path dir = fs::temp_directory_path() / ("thinvol-codecs-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir / "numcodecs_io.py") << kNumcodecsScript; }
  // Half smooth, half random: both paths of every compressor.
  Bytes input = compressibleBytes(60000, 8);
  const Bytes noise = randomBytes(40000, 9);
  input.insert(input.end(), noise.begin(), noise.end());
  writeFile(dir / "input.bin", input);
  const std::string py = "/usr/bin/python3 " + (dir / "numcodecs_io.py").string() + " ";

  ASSERT_EQ(std::system((py + "encode " + dir.string()).c_str()), 0);
  for (const auto& [name, chain] : interopChains()) {
    const Bytes enc = readFile(dir / ("nc-" + name));
    ASSERT_FALSE(enc.empty()) << name;
    auto dec = thinvol::zarr::decodeBytes(chain, enc, input.size(), "chunk");
    ASSERT_TRUE(dec.ok()) << name << ": " << dec.error().message();
    EXPECT_EQ(*dec, input) << name;
    writeFile(dir / ("ours-" + name), thinvol::zarr::encodeBytes(chain, input));
  }
  ASSERT_EQ(std::system((py + "decode " + dir.string()).c_str()), 0);
  for (const auto& [name, chain] : interopChains())
    EXPECT_EQ(readFile(dir / ("ours-" + name + ".out")), input) << name;
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

}  // namespace
