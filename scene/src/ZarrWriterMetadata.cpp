#include "ZarrWriterMetadata.hpp"

#include <nlohmann/json.hpp>

#include "scene/Check.hpp"

namespace thinvol::zarr {

namespace {

using nlohmann::json;

constexpr int kBloscLevel = 5;
constexpr int kZstdLevel = 3;

// Zarr order: slowest first.
json zyx(glm::ivec3 v) {
  return json::array({v.z, v.y, v.x});
}
json zyx(glm::dvec3 v) {
  return json::array({v.z, v.y, v.x});
}

const char* v2Dtype(VoxelType t) {
  switch (t) {
    case VoxelType::U8:
      return "|u1";
    case VoxelType::U16:
      return "<u2";
    case VoxelType::I16:
      return "<i2";
    case VoxelType::F32:
      return "<f4";
  }
  return "|u1";
}

json fillValue(VoxelType t) {
  return t == VoxelType::F32 ? json(0.0) : json(0);
}

json multiscale(const std::vector<ZarrLevelInfo>& levels, const std::string& name, bool v04) {
  json axes = json::array();
  for (const char* a : {"z", "y", "x"})
    axes.push_back({{"name", a}, {"type", "space"}, {"unit", "millimeter"}});
  json datasets = json::array();
  for (std::size_t l = 0; l < levels.size(); ++l)
    datasets.push_back(
        {{"path", std::to_string(l)},
         {"coordinateTransformations",
          json::array({{{"type", "scale"}, {"scale", zyx(levels[l].scale)}},
                       {{"type", "translation"}, {"translation", zyx(levels[l].translation)}}})}});
  json m;
  if (v04) m["version"] = "0.4";
  m["name"] = name;
  m["axes"] = axes;
  m["datasets"] = datasets;
  m["type"] = "mean";
  m["metadata"] = {{"description",
                    "2x2x2 mean of the level above; integers rounded half up; an odd last voxel "
                    "along an axis averaged with itself"},
                   {"method", "thinvol convert"}};
  return m;
}

}  // namespace

std::vector<BytesCodec> chunkCodecs(ZarrCodecChoice codec, VoxelType type) {
  BytesCodec c;
  c.typesize = int(bytesPerVoxel(type));
  switch (codec) {
    case ZarrCodecChoice::None:
      return {};
    case ZarrCodecChoice::BloscLz4:
    case ZarrCodecChoice::BloscZstd:
      c.kind = BytesCodec::Kind::Blosc;
      c.level = kBloscLevel;
      c.bloscCname = codec == ZarrCodecChoice::BloscLz4 ? "lz4" : "zstd";
      c.shuffle = BloscShuffle::Byte;
      c.blocksize = 0;
      return {c};
    case ZarrCodecChoice::Zstd:
      c.kind = BytesCodec::Kind::Zstd;
      c.level = kZstdLevel;
      return {c};
  }
  return {};
}

std::pair<std::string, std::string> arrayMetadata(const ZarrLevelInfo& level, VoxelType type,
                                                  ZarrCodecChoice codec, int zarrFormat) {
  const std::vector<BytesCodec> codecs = chunkCodecs(codec, type);
  if (zarrFormat == 2) {
    CHECK(level.shard == glm::ivec3(0));
    json compressor = nullptr;
    if (!codecs.empty() && codecs[0].kind == BytesCodec::Kind::Blosc)
      compressor = {{"id", "blosc"},
                    {"cname", codecs[0].bloscCname},
                    {"clevel", codecs[0].level},
                    {"shuffle", 1},
                    {"blocksize", 0}};
    else if (!codecs.empty())
      compressor = {{"id", "zstd"}, {"level", codecs[0].level}};
    json j = {{"zarr_format", 2},       {"shape", zyx(level.dims)}, {"chunks", zyx(level.chunk)},
              {"dtype", v2Dtype(type)}, {"compressor", compressor}, {"fill_value", fillValue(type)},
              {"order", "C"},           {"filters", nullptr},       {"dimension_separator", "/"}};
    return {".zarray", j.dump(2) + "\n"};
  }
  CHECK(zarrFormat == 3);
  json chain = json::array();
  json bytes = {{"name", "bytes"}};
  if (type != VoxelType::U8) bytes["configuration"] = {{"endian", "little"}};
  chain.push_back(bytes);
  for (const BytesCodec& c : codecs) {
    if (c.kind == BytesCodec::Kind::Blosc)
      chain.push_back({{"name", "blosc"},
                       {"configuration",
                        {{"cname", c.bloscCname},
                         {"clevel", c.level},
                         {"shuffle", "shuffle"},
                         {"typesize", c.typesize},
                         {"blocksize", 0}}}});
    else
      chain.push_back(
          {{"name", "zstd"}, {"configuration", {{"level", c.level}, {"checksum", false}}}});
  }
  const bool sharded = level.shard != glm::ivec3(0);
  if (sharded) {
    json index = json::array(
        {{{"name", "bytes"}, {"configuration", {{"endian", "little"}}}}, {{"name", "crc32c"}}});
    chain = json::array({{{"name", "sharding_indexed"},
                          {"configuration",
                           {{"chunk_shape", zyx(level.chunk)},
                            {"codecs", chain},
                            {"index_codecs", index},
                            {"index_location", "end"}}}}});
  }
  json j = {{"zarr_format", 3},
            {"node_type", "array"},
            {"shape", zyx(level.dims)},
            {"data_type", std::string(toString(type))},
            {"chunk_grid",
             {{"name", "regular"},
              {"configuration", {{"chunk_shape", zyx(sharded ? level.shard : level.chunk)}}}}},
            {"chunk_key_encoding", {{"name", "default"}, {"configuration", {{"separator", "/"}}}}},
            {"fill_value", fillValue(type)},
            {"codecs", chain},
            {"attributes", json::object()},
            {"dimension_names", json::array({"z", "y", "x"})}};
  return {"zarr.json", j.dump(2) + "\n"};
}

std::vector<std::pair<std::string, std::string>> groupMetadata(
    const std::vector<ZarrLevelInfo>& levels, int zarrFormat, const std::string& name) {
  if (zarrFormat == 2) {
    const json attrs = {{"multiscales", json::array({multiscale(levels, name, true)})}};
    return {{".zattrs", attrs.dump(2) + "\n"},
            {".zgroup", json({{"zarr_format", 2}}).dump(2) + "\n"}};
  }
  const json group = {
      {"zarr_format", 3},
      {"node_type", "group"},
      {"attributes",
       {{"ome",
         {{"version", "0.5"}, {"multiscales", json::array({multiscale(levels, name, false)})}}}}}};
  return {{"zarr.json", group.dump(2) + "\n"}};
}

}  // namespace thinvol::zarr
