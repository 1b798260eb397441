// Zarr array metadata (v2 .zarray, v3 zarr.json) and OME-NGFF multiscales
// (0.4 .zattrs, 0.5 attributes.ome), parsed and checked. Private to scene.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json_fwd.hpp>

#include "ZarrCodecs.hpp"
#include "scene/Result.hpp"
#include "scene/Volume.hpp"

namespace thinvol::zarr {

// How a chunk's bytes become elements: the bytes-to-bytes codecs, the byte
// order, and the order of the array dimensions in memory (slowest first:
// identity for C order, reversed for v2's F order, a v3 transpose's order).
struct ChunkCoding {
  std::vector<BytesCodec> codecs;
  bool bigEndian = false;
  std::vector<int> memoryOrder;
};

struct Sharding {
  std::vector<std::uint64_t> innerChunks;  // array order
  ChunkCoding inner;                       // the inner chunks' codecs
  ChunkCoding index;                       // the index's codecs (bytes + crc32c)
  bool indexAtEnd = true;
};

struct ArrayMeta {
  int zarrFormat = 2;
  std::vector<std::uint64_t> shape;   // array order (slowest first)
  std::vector<std::uint64_t> chunks;  // the stored chunk (or shard) shape
  VoxelType type = VoxelType::U8;
  ChunkCoding coding;  // of whole chunks (unsharded)
  std::optional<Sharding> sharding;
  double fill = 0.0;
  bool v3DefaultKeys = false;  // "c/1/2/3"; else v2-style "1.2.3"
  char separator = '.';
  std::vector<std::string> dimensionNames;  // v3, may be empty

  // The read unit: inner chunks when sharded.
  const std::vector<std::uint64_t>& readChunks() const {
    return sharding ? sharding->innerChunks : chunks;
  }
  // The key of the stored chunk (or shard) at coords, relative to the array.
  std::string chunkKey(const std::vector<std::uint64_t>& coords) const;
};

// Parses a v2 .zarray (format 2) or a v3 array zarr.json (format 3). Only
// what thinvol reads: numeric scalars u1/u2/i2/f4, the codecs of ZarrCodecs,
// transpose, sharding_indexed; anything else is Unsupported, one line.
Result<ArrayMeta> parseArrayMeta(const nlohmann::json& j, int format, const std::string& where);

// One level of an OME-NGFF multiscale image.
struct OmeLevel {
  std::string path;
  std::vector<double> scale, translation;  // array order, in the axes' units
};

struct OmeImage {
  std::vector<std::string> axisNames;  // array order
  std::vector<std::string> axisTypes;  // "space", "time", "channel", ""
  std::vector<double> toMm;            // per axis: unit -> mm (1 for non-space)
  std::vector<OmeLevel> levels;        // finest first
};

// The first multiscale image of a group's attributes (NGFF 0.4: the
// attributes themselves; 0.5: attributes["ome"]). nullopt: none.
Result<std::optional<OmeImage>> parseOmeMultiscales(const nlohmann::json& attributes,
                                                    const std::string& where);

// mm per unit of an NGFF space axis unit ("micrometer" -> 1e-3), or nullopt.
std::optional<double> unitToMm(const std::string& unit);

}  // namespace thinvol::zarr
