// Zarr v2/v3 array metadata and OME-NGFF 0.4/0.5 multiscales.
#include "ZarrMetadata.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include <nlohmann/json.hpp>

namespace thinvol::zarr {
namespace {

using nlohmann::json;

// Arrays of more dimensions than this are not volumes (and would be a way to
// make us loop or allocate on a hostile header).
constexpr std::size_t kMaxDims = 8;

Error unsupported(const std::string& where, std::string what) {
  return Error{ErrorCode::Unsupported, where, std::move(what)};
}

// A non-negative integer field (JSON integer, or a float with an integer value).
std::optional<std::uint64_t> asUint(const json& j) {
  if (j.is_number_unsigned()) return j.get<std::uint64_t>();
  if (j.is_number_integer()) {
    const auto v = j.get<std::int64_t>();
    return v >= 0 ? std::optional<std::uint64_t>(std::uint64_t(v)) : std::nullopt;
  }
  return std::nullopt;
}

Result<std::vector<std::uint64_t>> uintList(const json& j, const char* name,
                                            const std::string& where, bool positive) {
  if (!j.is_array() || j.empty() || j.size() > kMaxDims)
    return badInput(where, std::string("'") + name + "' must be a list of 1 to 8 integers");
  std::vector<std::uint64_t> out;
  for (const json& e : j) {
    auto v = asUint(e);
    if (!v || (positive && *v == 0) || *v > std::uint64_t(std::numeric_limits<std::int32_t>::max()))
      return badInput(where, std::string("'") + name + "' holds " + e.dump() +
                                 (positive ? ", not a positive integer below 2^31"
                                           : ", not an integer in [0, 2^31)"));
    out.push_back(*v);
  }
  return out;
}

std::optional<double> parseFill(const json& j) {
  if (j.is_null()) return 0.0;
  if (j.is_number()) return j.get<double>();
  if (j.is_boolean()) return j.get<bool>() ? 1.0 : 0.0;
  if (!j.is_string()) return std::nullopt;
  const std::string s = j.get<std::string>();
  if (s == "NaN") return std::numeric_limits<double>::quiet_NaN();
  if (s == "Infinity") return std::numeric_limits<double>::infinity();
  if (s == "-Infinity") return -std::numeric_limits<double>::infinity();
  if (s.size() == 10 && s.rfind("0x", 0) == 0) {  // v3: the bytes of a float32
    std::uint32_t bits = 0;
    for (char c : s.substr(2)) {
      const int d = std::isdigit(static_cast<unsigned char>(c)) ? c - '0'
                    : (c >= 'a' && c <= 'f')                    ? c - 'a' + 10
                    : (c >= 'A' && c <= 'F')                    ? c - 'A' + 10
                                                                : -1;
      if (d < 0) return std::nullopt;
      bits = bits << 4 | std::uint32_t(d);
    }
    float f;
    std::memcpy(&f, &bits, 4);
    return double(f);
  }
  return std::nullopt;
}

std::vector<int> identityOrder(std::size_t n) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  return order;
}

Result<BloscShuffle> bloscShuffle(const json& s, std::size_t typesize, const std::string& where) {
  if (s.is_number_integer()) {
    switch (s.get<std::int64_t>()) {
      case 0:
        return BloscShuffle::None;
      case 1:
        return BloscShuffle::Byte;
      case 2:
        return BloscShuffle::Bit;
      case -1:
        return typesize == 1 ? BloscShuffle::Bit : BloscShuffle::Byte;  // numcodecs AUTOSHUFFLE
      default:
        break;
    }
  } else if (s.is_string()) {
    const std::string v = s.get<std::string>();
    if (v == "noshuffle") return BloscShuffle::None;
    if (v == "shuffle") return BloscShuffle::Byte;
    if (v == "bitshuffle") return BloscShuffle::Bit;
  } else if (s.is_null()) {
    return BloscShuffle::Byte;
  }
  return badInput(where, "blosc shuffle " + s.dump() +
                             " is not one of 0, 1, 2, -1 or noshuffle, shuffle, bitshuffle");
}

// A numcodecs compressor (v2) or a v3 bytes-to-bytes codec's configuration.
Result<BytesCodec> bytesCodec(const std::string& name, const json& cfg, std::size_t typesize,
                              const std::string& where) {
  BytesCodec c;
  const json empty = json::object();
  const json& conf = cfg.is_object() ? cfg : empty;
  if (name == "blosc" || name == "numcodecs.blosc") {
    c.kind = BytesCodec::Kind::Blosc;
    c.bloscCname = conf.value("cname", std::string("lz4"));
    auto sh = bloscShuffle(conf.contains("shuffle") ? conf["shuffle"] : json(), typesize, where);
    if (!sh.ok()) return sh.error();
    c.shuffle = *sh;
    c.typesize = int(typesize);
  } else if (name == "zstd" || name == "numcodecs.zstd") {
    c.kind = BytesCodec::Kind::Zstd;
  } else if (name == "gzip" || name == "numcodecs.gzip") {
    c.kind = BytesCodec::Kind::Gzip;
  } else if (name == "zlib" || name == "numcodecs.zlib") {
    c.kind = BytesCodec::Kind::Zlib;
  } else if (name == "crc32c") {
    c.kind = BytesCodec::Kind::Crc32c;
  } else {
    return unsupported(where,
                       "codec '" + name + "' is not supported (none, blosc, zstd, gzip, zlib)");
  }
  return c;
}

Result<VoxelType> v3Type(const std::string& t, const std::string& where) {
  if (t == "uint8") return VoxelType::U8;
  if (t == "uint16") return VoxelType::U16;
  if (t == "int16") return VoxelType::I16;
  if (t == "float32") return VoxelType::F32;
  return unsupported(where,
                     "data type '" + t + "' is not supported (uint8, uint16, int16, float32)");
}

// v3 codec list -> coding (+ sharding, recursively one level deep).
Result<void> parseV3Codecs(const json& list, std::size_t ndim, VoxelType type, ChunkCoding& coding,
                           std::optional<Sharding>* sharding, const std::string& where, int depth) {
  if (!list.is_array() || list.empty() || list.size() > 16)
    return badInput(where, "'codecs' must be a list of 1 to 16 codecs");
  coding.memoryOrder = identityOrder(ndim);
  bool seenBytes = false;
  for (const json& c : list) {
    if (!c.is_object() || !c.contains("name") || !c["name"].is_string())
      return badInput(where, "a codec without a name: " + c.dump().substr(0, 80));
    const std::string name = c["name"].get<std::string>();
    const json cfg = c.contains("configuration") ? c["configuration"] : json::object();
    if (name == "transpose") {
      if (seenBytes) return badInput(where, "transpose after the array-to-bytes codec");
      const json order = cfg.is_object() && cfg.contains("order") ? cfg["order"] : json();
      std::vector<int> perm;
      if (order.is_string() && (order == "C" || order == "F")) {
        perm = identityOrder(ndim);
        if (order == "F") std::reverse(perm.begin(), perm.end());
      } else if (order.is_array() && order.size() == ndim) {
        std::vector<bool> seen(ndim, false);
        for (const json& o : order) {
          auto v = asUint(o);
          if (!v || *v >= ndim || seen[*v])
            return badInput(where, "transpose order " + order.dump() + " is not a permutation");
          seen[*v] = true;
          perm.push_back(int(*v));
        }
      } else {
        return badInput(where, "transpose order " + order.dump() + " is not a permutation");
      }
      // Orders compose: memory order = previous order permuted by this one.
      std::vector<int> composed(ndim);
      for (std::size_t i = 0; i < ndim; ++i) composed[i] = coding.memoryOrder[std::size_t(perm[i])];
      coding.memoryOrder = composed;
    } else if (name == "bytes" || name == "endian") {
      if (seenBytes) return badInput(where, "two array-to-bytes codecs");
      seenBytes = true;
      const std::string endian =
          cfg.is_object() ? cfg.value("endian", std::string("little")) : "little";
      if (endian != "little" && endian != "big")
        return badInput(where, "bytes endian '" + endian + "'");
      coding.bigEndian = endian == "big";
    } else if (name == "sharding_indexed") {
      if (seenBytes) return badInput(where, "two array-to-bytes codecs");
      seenBytes = true;
      if (!sharding || depth > 0) return unsupported(where, "nested sharding is not supported");
      if (!cfg.is_object()) return badInput(where, "sharding_indexed without a configuration");
      Sharding s;
      auto inner = uintList(cfg.value("chunk_shape", json()), "chunk_shape", where, true);
      if (!inner.ok()) return inner.error();
      if (inner->size() != ndim)
        return badInput(where, "sharding chunk_shape has the wrong number of dimensions");
      s.innerChunks = *inner;
      TV_TRY(parseV3Codecs(cfg.value("codecs", json()), ndim, type, s.inner, nullptr, where,
                           depth + 1));
      const json indexCodecs =
          cfg.contains("index_codecs")
              ? cfg["index_codecs"]
              : json::parse(
                    R"([{"name":"bytes","configuration":{"endian":"little"}},{"name":"crc32c"}])");
      TV_TRY(parseV3Codecs(indexCodecs, 1, VoxelType::U8, s.index, nullptr, where, depth + 1));
      const std::string loc = cfg.value("index_location", std::string("end"));
      if (loc != "end" && loc != "start") return badInput(where, "index_location '" + loc + "'");
      s.indexAtEnd = loc == "end";
      *sharding = std::move(s);
    } else {
      if (!seenBytes)
        return badInput(where, "codec '" + name + "' before the array-to-bytes codec");
      auto bc = bytesCodec(name, cfg, bytesPerVoxel(type), where);
      if (!bc.ok()) return bc.error();
      coding.codecs.push_back(*bc);
    }
  }
  if (!seenBytes) return badInput(where, "no array-to-bytes codec (bytes or sharding_indexed)");
  return {};
}

}  // namespace

std::string ArrayMeta::chunkKey(const std::vector<std::uint64_t>& coords) const {
  std::string key = v3DefaultKeys ? std::string("c") : std::string();
  for (std::size_t i = 0; i < coords.size(); ++i) {
    if (i > 0 || v3DefaultKeys) key += separator;
    key += std::to_string(coords[i]);
  }
  return key;
}

Result<ArrayMeta> parseArrayMetaImpl(const json& j, int format, const std::string& where) {
  if (!j.is_object()) return badInput(where, "array metadata is not a JSON object");
  ArrayMeta m;
  m.zarrFormat = format;
  auto shape = uintList(j.value("shape", json()), "shape", where, true);
  if (!shape.ok()) return shape.error();
  m.shape = *shape;
  const std::size_t n = m.shape.size();
  const json fill = j.contains("fill_value") ? j["fill_value"] : json();
  if (format == 2) {
    // An integer field read as one: value<int>() would convert any JSON
    // number, 2.2e121 too (undefined behaviour; found by fuzz_zarr_metadata).
    if (asUint(j.value("zarr_format", json())) != 2u)
      return badInput(where, "zarr_format is not 2");
    auto chunks = uintList(j.value("chunks", json()), "chunks", where, true);
    if (!chunks.ok()) return chunks.error();
    m.chunks = *chunks;
    const json dt = j.value("dtype", json());
    if (!dt.is_string())
      return unsupported(where,
                         "structured dtype " + dt.dump().substr(0, 60) + " is not supported");
    const std::string d = dt.get<std::string>();
    const char e = d.empty() ? '?' : d[0];
    const std::string base = (e == '<' || e == '>' || e == '|') ? d.substr(1) : d;
    if (base == "u1")
      m.type = VoxelType::U8;
    else if (base == "u2")
      m.type = VoxelType::U16;
    else if (base == "i2")
      m.type = VoxelType::I16;
    else if (base == "f4")
      m.type = VoxelType::F32;
    else
      return unsupported(where, "dtype '" + d + "' is not supported (u1, u2, i2, f4)");
    m.coding.bigEndian = e == '>';
    const std::string order = j.value("order", std::string("C"));
    if (order != "C" && order != "F") return badInput(where, "order '" + order + "' is not C or F");
    m.coding.memoryOrder = identityOrder(n);
    if (order == "F") std::reverse(m.coding.memoryOrder.begin(), m.coding.memoryOrder.end());
    const json filters = j.value("filters", json());
    if (!filters.is_null() && !(filters.is_array() && filters.empty()))
      return unsupported(where, "filters are not supported: " + filters.dump().substr(0, 60));
    const json comp = j.value("compressor", json());
    if (!comp.is_null()) {
      if (!comp.is_object() || !comp.contains("id") || !comp["id"].is_string())
        return badInput(where, "compressor without an id");
      auto bc = bytesCodec(comp["id"].get<std::string>(), comp, bytesPerVoxel(m.type), where);
      if (!bc.ok()) return bc.error();
      m.coding.codecs.push_back(*bc);
    }
    const std::string sep = j.value("dimension_separator", std::string("."));
    if (sep != "." && sep != "/") return badInput(where, "dimension_separator '" + sep + "'");
    m.separator = sep[0];
  } else {
    if (asUint(j.value("zarr_format", json())) != 3u)
      return badInput(where, "zarr_format is not 3");
    if (j.value("node_type", std::string()) != "array")
      return badInput(where, "node_type is not array");
    const json dt = j.value("data_type", json());
    if (!dt.is_string())
      return unsupported(where, "data_type " + dt.dump().substr(0, 60) + " is not supported");
    auto type = v3Type(dt.get<std::string>(), where);
    if (!type.ok()) return type.error();
    m.type = *type;
    const json grid = j.value("chunk_grid", json());
    if (!grid.is_object() || grid.value("name", std::string()) != "regular")
      return unsupported(where, "chunk_grid is not regular");
    const json gridCfg = grid.value("configuration", json::object());
    auto chunks = uintList(gridCfg.is_object() ? gridCfg.value("chunk_shape", json()) : json(),
                           "chunk_shape", where, true);
    if (!chunks.ok()) return chunks.error();
    m.chunks = *chunks;
    const json enc = j.value("chunk_key_encoding", json::object());
    const std::string encName = enc.is_object() ? enc.value("name", std::string("default")) : "";
    const json encCfg = enc.is_object() ? enc.value("configuration", json::object()) : json();
    if (encName == "default") {
      m.v3DefaultKeys = true;
      m.separator = '/';
    } else if (encName == "v2") {
      m.separator = '.';
    } else {
      return unsupported(where, "chunk_key_encoding '" + encName + "'");
    }
    if (encCfg.is_object() && encCfg.contains("separator")) {
      const json s = encCfg["separator"];
      if (!s.is_string() || (s != "/" && s != "."))
        return badInput(where, "chunk key separator " + s.dump());
      m.separator = s.get<std::string>()[0];
    }
    TV_TRY(parseV3Codecs(j.value("codecs", json()), n, m.type, m.coding, &m.sharding, where, 0));
    if (m.sharding) {
      for (std::size_t i = 0; i < n; ++i)
        if (m.sharding->innerChunks[i] == 0 || m.chunks[i] % m.sharding->innerChunks[i] != 0)
          return badInput(where, "the shard shape is not a multiple of the inner chunk shape");
    }
    const json names = j.value("dimension_names", json());
    if (names.is_array() && names.size() == n)
      for (const json& nm : names)
        m.dimensionNames.push_back(nm.is_string() ? nm.get<std::string>() : "");
  }
  if (m.chunks.size() != n) return badInput(where, "chunk shape and shape have different lengths");
  auto f = parseFill(fill);
  if (!f) return badInput(where, "fill_value " + fill.dump().substr(0, 40) + " is not a number");
  m.fill = *f;
  return m;
}

// nlohmann's accessors throw on a field of the wrong type: one line instead.
Result<ArrayMeta> parseArrayMeta(const json& j, int format, const std::string& where) {
  try {
    return parseArrayMetaImpl(j, format, where);
  } catch (const json::exception& e) {
    return badInput(where, std::string("array metadata: a field has the wrong type (") +
                               std::string(e.what()).substr(0, 80) + ")");
  }
}

std::optional<double> unitToMm(const std::string& unit) {
  static const std::pair<const char*, double> kUnits[] = {
      {"millimeter", 1.0}, {"micrometer", 1e-3}, {"nanometer", 1e-6}, {"centimeter", 10.0},
      {"meter", 1000.0},   {"angstrom", 1e-7},   {"picometer", 1e-9}, {"decimeter", 100.0},
      {"kilometer", 1e6},  {"mm", 1.0},          {"um", 1e-3},        {"µm", 1e-3},
      {"nm", 1e-6},        {"cm", 10.0},         {"m", 1000.0}};
  for (const auto& [name, factor] : kUnits)
    if (unit == name) return factor;
  return std::nullopt;
}

Result<std::optional<OmeImage>> parseOmeImpl(const json& attributesIn, const std::string& where) {
  const json* attrs = &attributesIn;
  if (attrs->is_object() && attrs->contains("ome") && (*attrs)["ome"].is_object())
    attrs = &(*attrs)["ome"];
  if (!attrs->is_object() || !attrs->contains("multiscales")) return std::optional<OmeImage>{};
  const json& ms = (*attrs)["multiscales"];
  if (!ms.is_array() || ms.empty() || !ms[0].is_object())
    return badInput(where, "'multiscales' is not a list of images");
  const json& image = ms[0];
  OmeImage out;
  const json axes = image.value("axes", json());
  if (!axes.is_array() || axes.empty() || axes.size() > kMaxDims)
    return badInput(where, "multiscales 'axes' must be a list of 1 to 8 axes");
  for (const json& a : axes) {
    std::string name, type, unit;
    if (a.is_string()) {  // NGFF 0.3: names only
      name = a.get<std::string>();
      type = (name == "x" || name == "y" || name == "z") ? "space" : "";
    } else if (a.is_object()) {
      name = a.value("name", std::string());
      type = a.value("type", std::string());
      unit = a.value("unit", std::string());
    } else {
      return badInput(where, "an axis is neither a name nor an object");
    }
    double toMm = 1.0;
    if (type == "space" && !unit.empty()) {
      auto f = unitToMm(unit);
      if (!f) return unsupported(where, "space unit '" + unit + "' is not a length unit");
      toMm = *f;
    }
    out.axisNames.push_back(name);
    out.axisTypes.push_back(type);
    out.toMm.push_back(toMm);
  }
  const std::size_t n = out.axisNames.size();
  // Reads a list of coordinate transformations into scale and translation.
  auto transforms = [&](const json& list, std::vector<double>& scale,
                        std::vector<double>& translation) -> Result<void> {
    if (list.is_null()) return {};
    if (!list.is_array() || list.size() > 4)
      return badInput(where, "coordinateTransformations is not a short list");
    for (const json& t : list) {
      const std::string type = t.is_object() ? t.value("type", std::string()) : "";
      if (type == "identity") continue;
      if (type != "scale" && type != "translation")
        return unsupported(where, "coordinate transformation '" + type +
                                      "' is not supported (scale, translation)");
      const json v = t.value(type, json());
      if (!v.is_array() || v.size() != n)
        return badInput(where, type + " must have one number per axis (" + std::to_string(n) + ")");
      std::vector<double>& dst = type == "scale" ? scale : translation;
      for (std::size_t i = 0; i < n; ++i) {
        if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
          return badInput(where, type + " holds " + v[i].dump() + ", not a finite number");
        const double x = v[i].get<double>();
        if (type == "scale") {
          if (!(x > 0))
            return badInput(where, "scale holds " + v[i].dump() + ", not a positive number");
          dst[i] *= x;
          translation[i] *= x;  // a scale after a translation scales it too
        } else {
          dst[i] += x;
        }
      }
    }
    return {};
  };
  const json datasets = image.value("datasets", json());
  if (!datasets.is_array() || datasets.empty() || datasets.size() > 64)
    return badInput(where, "multiscales 'datasets' must list 1 to 64 levels");
  for (const json& d : datasets) {
    OmeLevel level;
    if (!d.is_object() || !d.contains("path") || !d["path"].is_string())
      return badInput(where, "a dataset without a path");
    level.path = d["path"].get<std::string>();
    if (level.path.empty() || level.path.find("..") != std::string::npos ||
        level.path.front() == '/')
      return badInput(where, "dataset path '" + level.path + "' is not inside the image");
    level.scale.assign(n, 1.0);
    level.translation.assign(n, 0.0);
    TV_TRY(
        transforms(d.value("coordinateTransformations", json()), level.scale, level.translation));
    TV_TRY(transforms(image.value("coordinateTransformations", json()), level.scale,
                      level.translation));
    out.levels.push_back(std::move(level));
  }
  return std::optional<OmeImage>(std::move(out));
}

Result<std::optional<OmeImage>> parseOmeMultiscales(const json& attributes,
                                                    const std::string& where) {
  try {
    return parseOmeImpl(attributes, where);
  } catch (const json::exception& e) {
    return badInput(where, std::string("multiscales: a field has the wrong type (") +
                               std::string(e.what()).substr(0, 80) + ")");
  }
}

}  // namespace thinvol::zarr
