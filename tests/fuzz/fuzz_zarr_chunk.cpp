// The chunk decoder (decodeBytes) on arbitrary chunk bytes, through each
// codec chain the reader builds: input byte 0 picks the chain, bytes 1-3 the
// expected decoded size (at most 4 MiB, the bound a source gives), the rest
// is the stored chunk. A decode must return the expected size or an error,
// and never allocate far beyond it.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "ZarrCodecs.hpp"

namespace {

using thinvol::zarr::BloscShuffle;
using thinvol::zarr::BytesCodec;
using Kind = BytesCodec::Kind;

BytesCodec codec(Kind kind, int typesize = 1, BloscShuffle shuffle = BloscShuffle::Byte) {
  BytesCodec c;
  c.kind = kind;
  c.typesize = typesize;
  c.shuffle = shuffle;
  return c;
}

const std::vector<std::vector<BytesCodec>>& chains() {
  static const std::vector<std::vector<BytesCodec>> all = {
      {},  // raw: the size check alone
      {codec(Kind::Blosc, 1)},
      {codec(Kind::Blosc, 2, BloscShuffle::Bit)},
      {codec(Kind::Blosc, 4, BloscShuffle::None)},
      {codec(Kind::Zstd)},
      {codec(Kind::Gzip)},
      {codec(Kind::Zlib)},
      {codec(Kind::Crc32c)},
      {codec(Kind::Zstd), codec(Kind::Crc32c)},  // a v3 chunk with a checksum
      {codec(Kind::Blosc, 2), codec(Kind::Crc32c)},
      {codec(Kind::Gzip), codec(Kind::Zstd)},  // two compressors: each bound by the next
  };
  return all;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 4) return 0;
  const auto& chain = chains()[data[0] % chains().size()];
  const std::size_t expected =
      (std::size_t(data[1]) | std::size_t(data[2]) << 8 | std::size_t(data[3]) << 16) % (4u << 20);
  const std::span<const std::byte> chunk(reinterpret_cast<const std::byte*>(data + 4), size - 4);
  auto r = thinvol::zarr::decodeBytes(chain, chunk, expected, "fuzz");
  if (r.ok() && r->size() != expected) __builtin_trap();  // the contract: exactly expectedBytes
  return 0;
}
