#include "ZarrCodecs.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <memory>

#include <blosc.h>
#include <zlib.h>
#include <zstd.h>

#include "scene/Check.hpp"

namespace thinvol::zarr {

namespace {

using Bytes = std::vector<std::byte>;
using Kind = BytesCodec::Kind;

// The most bytes encoding n bytes with one codec can produce. Decoding an
// intermediate stage of a chain (whose exact size nobody declares) is bounded
// by this, applied to the final size, so a hostile stream never makes us
// allocate more than the honest encoder could have written.
std::size_t encodedBound(const BytesCodec& c, std::size_t n) {
  switch (c.kind) {
    case Kind::Blosc:
      return n + BLOSC_MAX_OVERHEAD;
    case Kind::Zstd:
      return ZSTD_compressBound(n);
    case Kind::Gzip:
    case Kind::Zlib:
      // deflate's stored-block worst case plus the gzip header and trailer.
      return n + n / 1000 + 64;
    case Kind::Crc32c:
      return n + 4;
  }
  return n;
}

std::string sizeMismatch(const char* codec, std::size_t got, std::size_t want) {
  return std::string(codec) + " data decodes to " + std::to_string(got) + " bytes, expected " +
         std::to_string(want);
}

// ---- crc32c -------------------------------------------------------------

constexpr std::array<std::uint32_t, 256> makeCrc32cTable() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;  // reflected
    t[i] = c;
  }
  return t;
}
constexpr auto kCrc32cTable = makeCrc32cTable();

// ---- blosc --------------------------------------------------------------

Result<Bytes> bloscDecode(std::span<const std::byte> in, std::size_t bound, bool exact,
                          const std::string& where) {
  if (in.size() < BLOSC_MIN_HEADER_LENGTH)
    return badInput(where, "blosc data is truncated (" + std::to_string(in.size()) + " bytes)");
  std::size_t nbytes = 0, cbytes = 0, blocksize = 0;
  blosc_cbuffer_sizes(in.data(), &nbytes, &cbytes, &blocksize);
  if (cbytes == 0 || cbytes > in.size())
    return badInput(where, "blosc header declares " + std::to_string(cbytes) +
                               " compressed bytes, the data has " + std::to_string(in.size()));
  if (exact ? nbytes != bound : nbytes > bound)
    return badInput(where, "blosc header declares " + std::to_string(nbytes) + " bytes, expected " +
                               (exact ? "" : "at most ") + std::to_string(bound));
  std::size_t validated = 0;
  if (blosc_cbuffer_validate(in.data(), in.size(), &validated) != 0 || validated != nbytes)
    return badInput(where, "blosc header is invalid");
  Bytes out(nbytes);
  if (nbytes == 0) return out;
  const int n = blosc_decompress_ctx(in.data(), out.data(), out.size(), 1);
  if (n < 0 || std::size_t(n) != nbytes) return badInput(where, "blosc data is corrupt");
  return out;
}

Bytes bloscEncode(const BytesCodec& c, std::span<const std::byte> in) {
  CHECK_MSG(in.size() <= std::size_t(BLOSC_MAX_BUFFERSIZE), "blosc input too large");
  CHECK_MSG(c.typesize >= 1 && c.typesize <= BLOSC_MAX_TYPESIZE, "blosc typesize out of range");
  const int shuffle = c.shuffle == BloscShuffle::None   ? BLOSC_NOSHUFFLE
                      : c.shuffle == BloscShuffle::Byte ? BLOSC_SHUFFLE
                                                        : BLOSC_BITSHUFFLE;
  Bytes out(in.size() + BLOSC_MAX_OVERHEAD);
  const int n = blosc_compress_ctx(std::clamp(c.level, 0, 9), shuffle, std::size_t(c.typesize),
                                   in.size(), in.data(), out.data(), out.size(),
                                   c.bloscCname.c_str(), std::size_t(std::max(c.blocksize, 0)), 1);
  CHECK_MSG(n > 0, "blosc compression failed (compressor '" + c.bloscCname + "')");
  out.resize(std::size_t(n));
  return out;
}

// ---- zstd ---------------------------------------------------------------

Result<Bytes> zstdDecode(std::span<const std::byte> in, std::size_t bound, bool exact,
                         const std::string& where) {
  // Check every frame's header first: a declared content size that cannot be
  // right is an error before anything is allocated.
  std::uint64_t declared = 0;
  bool allDeclared = true;
  for (std::size_t at = 0; at < in.size();) {
    const void* p = in.data() + at;
    const std::size_t left = in.size() - at;
    const unsigned long long fcs = ZSTD_getFrameContentSize(p, left);
    if (fcs == ZSTD_CONTENTSIZE_ERROR) return badInput(where, "zstd data is not a zstd frame");
    const std::size_t frameBytes = ZSTD_findFrameCompressedSize(p, left);
    if (ZSTD_isError(frameBytes)) return badInput(where, "zstd data is truncated or corrupt");
    if (fcs == ZSTD_CONTENTSIZE_UNKNOWN)
      allDeclared = false;
    else
      declared += fcs;
    if (declared > bound)
      return badInput(where, "zstd frame declares " + std::to_string(declared) +
                                 " bytes, expected " + (exact ? "" : "at most ") +
                                 std::to_string(bound));
    at += frameBytes;
  }
  if (in.empty()) return badInput(where, "zstd data is empty");
  if (exact && allDeclared && declared != bound)
    return badInput(where, "zstd frame declares " + std::to_string(declared) + " bytes, expected " +
                               std::to_string(bound));

  std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> dctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
  CHECK_MSG(dctx != nullptr, "ZSTD_createDCtx failed");
  // A stable output buffer: the decoder uses our buffer as its window and
  // allocates none of its own, whatever window size a frame asks for
  // (ZSTD_d_stableOutBuffer, zstd >= 1.4.4).
  CHECK(!ZSTD_isError(ZSTD_DCtx_setParameter(dctx.get(), ZSTD_d_experimentalParam2, 1)));
  Bytes out(bound + 1);  // one spare byte tells "too long" from "exactly full"
  ZSTD_inBuffer ib{in.data(), in.size(), 0};
  ZSTD_outBuffer ob{out.data(), out.size(), 0};
  std::size_t ret = 1;
  while (true) {
    const std::size_t inBefore = ib.pos, outBefore = ob.pos;
    ret = ZSTD_decompressStream(dctx.get(), &ob, &ib);
    if (ZSTD_isError(ret))
      return badInput(where, std::string("zstd data is corrupt (") + ZSTD_getErrorName(ret) + ")");
    if (ob.pos > bound)
      return badInput(
          where, std::string("zstd data decodes to more than ") + std::to_string(bound) + " bytes");
    if (ret == 0 && ib.pos == ib.size) break;
    if (ib.pos == inBefore && ob.pos == outBefore) return badInput(where, "zstd data is truncated");
  }
  out.resize(ob.pos);
  if (exact && out.size() != bound) return badInput(where, sizeMismatch("zstd", out.size(), bound));
  return out;
}

Bytes zstdEncode(const BytesCodec& c, std::span<const std::byte> in) {
  Bytes out(ZSTD_compressBound(in.size()));
  std::unique_ptr<ZSTD_CCtx, decltype(&ZSTD_freeCCtx)> cctx(ZSTD_createCCtx(), ZSTD_freeCCtx);
  CHECK_MSG(cctx != nullptr, "ZSTD_createCCtx failed");
  const std::size_t n = ZSTD_compressCCtx(cctx.get(), out.data(), out.size(), in.data(), in.size(),
                                          std::clamp(c.level, ZSTD_minCLevel(), ZSTD_maxCLevel()));
  CHECK_MSG(!ZSTD_isError(n), std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

// ---- gzip / zlib --------------------------------------------------------

// zlib's counters are 32 bits: feed and drain in pieces.
constexpr std::size_t kZlibStep = std::size_t(1) << 30;

// Hands zlib the next piece of `in` once it has used up the last one.
void feedInput(z_stream& zs, std::span<const std::byte> in, std::size_t& inPos) {
  if (zs.avail_in != 0 || inPos >= in.size()) return;
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(in.data() + inPos));
  zs.avail_in = uInt(std::min(kZlibStep, in.size() - inPos));
  inPos += zs.avail_in;
}

Result<Bytes> inflateDecode(std::span<const std::byte> in, std::size_t bound, bool exact, bool gzip,
                            const std::string& where) {
  const char* name = gzip ? "gzip" : "zlib";
  z_stream zs{};
  CHECK(inflateInit2(&zs, gzip ? 16 + MAX_WBITS : MAX_WBITS) == Z_OK);
  Bytes out(bound + 1);
  std::size_t inPos = 0, outPos = 0;
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    feedInput(zs, in, inPos);
    if (zs.avail_out == 0 && outPos < out.size()) {
      zs.next_out = reinterpret_cast<Bytef*>(out.data() + outPos);
      zs.avail_out = uInt(std::min(kZlibStep, out.size() - outPos));
      outPos += zs.avail_out;
    }
    const uLong inBefore = zs.total_in, outBefore = zs.total_out;
    rc = inflate(&zs, Z_NO_FLUSH);
    if (rc == Z_NEED_DICT || rc == Z_DATA_ERROR || rc == Z_MEM_ERROR || rc == Z_STREAM_ERROR) {
      inflateEnd(&zs);
      return badInput(where, std::string(name) + " data is corrupt");
    }
    if (zs.total_out > bound) {
      inflateEnd(&zs);
      return badInput(where, std::string(name) + " data decodes to more than " +
                                 std::to_string(bound) + " bytes");
    }
    if (rc != Z_STREAM_END && zs.total_in == inBefore && zs.total_out == outBefore &&
        inPos == in.size() && zs.avail_in == 0) {
      inflateEnd(&zs);
      return badInput(where, std::string(name) + " data is truncated");
    }
  }
  const std::size_t produced = zs.total_out;
  const bool trailing = zs.avail_in > 0 || inPos < in.size();
  inflateEnd(&zs);
  if (trailing) return badInput(where, std::string(name) + " data has trailing bytes");
  out.resize(produced);
  if (exact && out.size() != bound) return badInput(where, sizeMismatch(name, out.size(), bound));
  return out;
}

Bytes deflateEncode(const BytesCodec& c, std::span<const std::byte> in, bool gzip) {
  z_stream zs{};
  CHECK(deflateInit2(&zs, std::clamp(c.level, 0, 9), Z_DEFLATED, gzip ? 16 + MAX_WBITS : MAX_WBITS,
                     8, Z_DEFAULT_STRATEGY) == Z_OK);
  Bytes out(deflateBound(&zs, uLong(in.size())) + 64);
  std::size_t inPos = 0;
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    feedInput(zs, in, inPos);
    if (zs.avail_out == 0) {
      const std::size_t at = zs.total_out;
      if (at == out.size()) out.resize(out.size() + 4096);
      zs.next_out = reinterpret_cast<Bytef*>(out.data() + at);
      zs.avail_out = uInt(std::min(kZlibStep, out.size() - at));
    }
    rc = deflate(&zs, inPos == in.size() ? Z_FINISH : Z_NO_FLUSH);
    CHECK_MSG(rc == Z_OK || rc == Z_STREAM_END || rc == Z_BUF_ERROR, "deflate failed");
  }
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

Result<Bytes> decodeOne(const BytesCodec& c, std::span<const std::byte> in, std::size_t bound,
                        bool exact, const std::string& where) {
  switch (c.kind) {
    case Kind::Blosc:
      return bloscDecode(in, bound, exact, where);
    case Kind::Zstd:
      return zstdDecode(in, bound, exact, where);
    case Kind::Gzip:
      return inflateDecode(in, bound, exact, true, where);
    case Kind::Zlib:
      return inflateDecode(in, bound, exact, false, where);
    case Kind::Crc32c: {
      if (in.size() < 4) return badInput(where, "crc32c data is shorter than its checksum");
      const std::size_t n = in.size() - 4;
      if (exact ? n != bound : n > bound) return badInput(where, sizeMismatch("crc32c", n, bound));
      std::uint32_t stored = 0;
      for (int i = 3; i >= 0; --i) stored = (stored << 8) | std::uint32_t(in[n + std::size_t(i)]);
      if (stored != crc32c(in.first(n))) return badInput(where, "crc32c checksum mismatch");
      return Bytes(in.begin(), in.begin() + std::ptrdiff_t(n));
    }
  }
  return badInput(where, "unknown codec");
}

}  // namespace

std::uint32_t crc32c(std::span<const std::byte> data) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::byte b : data) c = kCrc32cTable[(c ^ std::uint32_t(b)) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

Result<std::vector<std::byte>> decodeBytes(std::span<const BytesCodec> chain,
                                           std::span<const std::byte> data,
                                           std::size_t expectedBytes, const std::string& where) {
  if (chain.empty()) {
    if (data.size() != expectedBytes)
      return badInput(where, "chunk has " + std::to_string(data.size()) + " bytes, expected " +
                                 std::to_string(expectedBytes));
    return Bytes(data.begin(), data.end());
  }
  // bounds[i]: the most bytes codec i may decode to (the input of codec i-1).
  std::vector<std::size_t> bounds(chain.size());
  bounds[0] = expectedBytes;
  for (std::size_t i = 1; i < chain.size(); ++i) {
    const std::size_t b = encodedBound(chain[i - 1], bounds[i - 1]);
    bounds[i] = b < bounds[i - 1] ? std::numeric_limits<std::size_t>::max() : b;  // overflow
  }
  Bytes current;
  std::span<const std::byte> in = data;
  for (std::size_t i = chain.size(); i-- > 0;) {
    Result<Bytes> r = decodeOne(chain[i], in, bounds[i], i == 0, where);
    if (!r.ok()) return r.error();
    current = std::move(r).value();
    in = current;
  }
  return current;
}

std::vector<std::byte> encodeBytes(std::span<const BytesCodec> chain,
                                   std::span<const std::byte> data) {
  Bytes current;
  std::span<const std::byte> in = data;  // the first codec reads the caller's bytes
  for (const BytesCodec& c : chain) {
    switch (c.kind) {
      case Kind::Blosc:
        current = bloscEncode(c, in);
        break;
      case Kind::Zstd:
        current = zstdEncode(c, in);
        break;
      case Kind::Gzip:
        current = deflateEncode(c, in, true);
        break;
      case Kind::Zlib:
        current = deflateEncode(c, in, false);
        break;
      case Kind::Crc32c: {
        const std::uint32_t crc = crc32c(in);
        Bytes withCrc;
        withCrc.reserve(in.size() + 4);
        withCrc.assign(in.begin(), in.end());
        for (int i = 0; i < 4; ++i) withCrc.push_back(std::byte((crc >> (8 * i)) & 0xFFu));
        current = std::move(withCrc);
        break;
      }
    }
    in = current;
  }
  if (chain.empty()) current.assign(data.begin(), data.end());
  return current;
}

}  // namespace thinvol::zarr
