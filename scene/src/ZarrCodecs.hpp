// The bytes-to-bytes codecs of Zarr v2 compressors and v3 codec chains:
// blosc (lz4, lz4hc, blosclz, zstd, zlib; no/byte/bit shuffle), zstd, gzip,
// zlib and crc32c, through Debian's libblosc, libzstd and zlib. Private to
// scene (ZarrSource reads with them, ZarrWriter writes with them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "scene/Result.hpp"

namespace thinvol::zarr {

enum class BloscShuffle : std::uint8_t { None, Byte, Bit };

struct BytesCodec {
  enum class Kind : std::uint8_t { Blosc, Zstd, Gzip, Zlib, Crc32c };
  Kind kind = Kind::Zstd;
  int level = 5;                   // compression level (encode only)
  std::string bloscCname = "lz4";  // blosc: lz4, lz4hc, blosclz, zstd, zlib
  BloscShuffle shuffle = BloscShuffle::Byte;
  int typesize = 1;   // blosc: bytes per element for the shuffle
  int blocksize = 0;  // blosc: 0 = automatic
};

// Undoes a codec chain: the codecs were applied in chain order when encoding,
// so they are undone last to first. The decoded result must be exactly
// expectedBytes long; anything else (a truncated or garbled stream, a blosc
// or zstd header that declares another size, a crc32c mismatch) is an error
// with where and a one-line what. Never allocates more than expectedBytes
// plus a small constant, whatever the input declares.
Result<std::vector<std::byte>> decodeBytes(std::span<const BytesCodec> chain,
                                           std::span<const std::byte> data,
                                           std::size_t expectedBytes, const std::string& where);

// Applies a codec chain in order (first codec first).
std::vector<std::byte> encodeBytes(std::span<const BytesCodec> chain,
                                   std::span<const std::byte> data);

// CRC-32C (Castagnoli), as Zarr v3's crc32c codec appends it (little endian).
std::uint32_t crc32c(std::span<const std::byte> data);

}  // namespace thinvol::zarr
