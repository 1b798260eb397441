// The metadata documents ZarrWriter writes: Zarr v2 .zarray / v3 array
// zarr.json per level, and the group with its OME-NGFF multiscales (0.4
// .zgroup + .zattrs, 0.5 zarr.json with attributes.ome). Private to scene.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "ZarrCodecs.hpp"
#include "scene/Volume.hpp"
#include "scene/ZarrWriter.hpp"

namespace thinvol::zarr {

// The bytes-to-bytes codecs of a chunk (the inner chunk when sharded).
std::vector<BytesCodec> chunkCodecs(ZarrCodecChoice codec, VoxelType type);

// The array metadata file of a level: its name (".zarray", "zarr.json") and text.
std::pair<std::string, std::string> arrayMetadata(const ZarrLevelInfo& level, VoxelType type,
                                                  ZarrCodecChoice codec, int zarrFormat);

// The group's files in the order they are written (the one that makes the
// folder a group last).
std::vector<std::pair<std::string, std::string>> groupMetadata(
    const std::vector<ZarrLevelInfo>& levels, int zarrFormat, const std::string& name);

}  // namespace thinvol::zarr
