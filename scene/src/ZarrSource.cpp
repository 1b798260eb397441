// OME-Zarr (NGFF 0.4 on Zarr v2, 0.5 on Zarr v3) and bare Zarr arrays as a
// VolumeSource: metadata read at open, chunks (and shard indexes) on request.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "SourceFactories.hpp"
#include "ZarrMetadata.hpp"
#include "scene/ByteStore.hpp"

namespace thinvol::source {
namespace {

using nlohmann::json;

constexpr std::uint64_t kMaxMetadataBytes = 16u << 20;
// Stored chunks may be a little larger than raw (incompressible data plus a
// codec header): allow this much, never more.
std::uint64_t maxStoredBytes(std::uint64_t raw) {
  return raw + raw / 8 + (1u << 16);
}

constexpr std::uint64_t kEmptyShardEntry = ~std::uint64_t(0);

// Runs fn(i) for i in [0, n) on up to hardware_concurrency threads.
template <class Fn>
void parallelFor(std::size_t n, Fn&& fn) {
  const std::size_t threads =
      std::min<std::size_t>(n, std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (std::size_t i; (i = next++) < n;) fn(i);
    });
  for (auto& th : pool) th.join();
}

Result<std::optional<json>> readJson(ByteStore& store, const std::string& key) {
  ByteRequest r{key};
  r.maxBytes = kMaxMetadataBytes;
  auto blob = store.fetchOne(r);
  if (!blob.ok()) return blob.error();
  if (!*blob) return std::optional<json>{};
  const auto& b = **blob;
  json j = json::parse(reinterpret_cast<const char*>(b.data()),
                       reinterpret_cast<const char*>(b.data()) + b.size(), nullptr,
                       /*allow_exceptions=*/false);
  if (j.is_discarded()) return badInput(store.describe(key), "not valid JSON");
  return std::optional<json>(std::move(j));
}

// Answers read ahead in one fetch (a pyramid's level metadata: over HTTP,
// in parallel), each handed out once; every other request goes to the
// store. Also keeps what was read already (a bare array's .zarray).
class ReadAhead final : public ByteStore {
 public:
  explicit ReadAhead(ByteStore& inner) : inner_(inner) {}
  void keep(const std::string& key, Result<Blob> blob) {
    ahead_.insert_or_assign(key, std::move(blob));
  }
  void readAhead(const std::vector<std::string>& keys) {
    std::vector<ByteRequest> requests;
    for (const std::string& k : keys) {
      ByteRequest r{k};
      r.maxBytes = kMaxMetadataBytes;
      requests.push_back(r);
    }
    auto results = inner_.fetch(requests);
    for (std::size_t i = 0; i < keys.size(); ++i) keep(keys[i], std::move(results[i]));
  }
  std::vector<Result<Blob>> fetch(std::span<const ByteRequest> requests) override {
    std::vector<Result<Blob>> out;
    for (const ByteRequest& r : requests) {
      auto it = ahead_.find(r.key);
      if (it != ahead_.end() && r.offset == 0 && r.length == ByteRequest::kWhole && !r.suffix &&
          r.maxBytes == kMaxMetadataBytes) {
        out.push_back(std::move(it->second));
        ahead_.erase(it);
      } else {
        out.push_back(inner_.fetchOne(r));
      }
    }
    return out;
  }
  std::string describe(std::string_view key) const override { return inner_.describe(key); }

 private:
  ByteStore& inner_;
  std::map<std::string, Result<Blob>> ahead_;
};

// The bytes of a JSON document already parsed (to hand it on as read).
Blob jsonBlob(const json& j) {
  const std::string text = j.dump();
  std::vector<std::byte> bytes(text.size());
  std::memcpy(bytes.data(), text.data(), text.size());
  return Blob(std::move(bytes));
}

// One resolution level: its array and where our x, y, z are in its dims.
struct LevelArray {
  zarr::ArrayMeta meta;
  std::string prefix;                // key prefix of the array in the store ("0/", or "")
  int dim[3] = {-1, -1, -1};         // array dimension of our x, y, z (-1: absent, size 1)
  std::vector<std::byte> fillChunk;  // a decoded chunk of this level's fill value

  std::uint64_t dimSize(int axis, const std::vector<std::uint64_t>& v) const {
    return dim[axis] < 0 ? 1 : v[std::size_t(dim[axis])];
  }
};

struct ShardIndex {
  std::vector<std::uint64_t> entries;  // (offset, nbytes) per inner chunk, C order
};

// Propagates an error from a Result<void> into every chunk result.
#define TV_TRY_VEC(expr)                     \
  do {                                       \
    auto tv_r_ = (expr);                     \
    if (!tv_r_.ok()) {                       \
      for (auto& o : out) o = tv_r_.error(); \
      return out;                            \
    }                                        \
  } while (false)

class ZarrSource final : public VolumeSource {
 public:
  ZarrSource(std::unique_ptr<ByteStore> store, std::vector<LevelArray> arrays, std::string name,
             std::string format, std::vector<SourceLevel> levels)
      : store_(std::move(store)), arrays_(std::move(arrays)) {
    name_ = std::move(name);
    format_ = std::move(format);
    levels_ = std::move(levels);
    type_ = arrays_.front().meta.type;
    fill_ = arrays_.front().meta.fill;
    absent_.resize(arrays_.size());
    present_.resize(arrays_.size());
  }

  std::vector<Result<ChunkData>> readChunks(int level,
                                            std::span<const glm::ivec3> chunks) override {
    const LevelArray& a = arrays_.at(std::size_t(level));
    for (glm::ivec3 c : chunks)
      CHECK(glm::all(glm::greaterThanEqual(c, glm::ivec3(0))) &&
            glm::all(glm::lessThan(c, levels_[std::size_t(level)].chunkCount())));
    std::vector<Result<ChunkData>> out(chunks.size(), Result<ChunkData>(ChunkData{}));
    // Where each chunk's bytes are: (key, offset, length) or absent.
    std::vector<ByteRequest> requests;
    std::vector<std::size_t> requestOf;  // index into chunks
    if (a.meta.sharding) {
      TV_TRY_VEC(locateInShards(level, chunks, out, requests, requestOf));
    } else {
      std::lock_guard lock(mutex_);
      for (std::size_t i = 0; i < chunks.size(); ++i) {
        if (absent_[std::size_t(level)].count(chunkId(level, chunks[i]))) continue;
        ByteRequest r{a.prefix + a.meta.chunkKey(arrayCoords(a, chunks[i], a.meta.chunks))};
        r.maxBytes = maxStoredBytes(rawChunkBytes(a));
        requests.push_back(std::move(r));
        requestOf.push_back(i);
      }
    }
    auto blobs = store_->fetch(requests);
    const zarr::ChunkCoding& coding = a.meta.sharding ? a.meta.sharding->inner : a.meta.coding;
    parallelFor(requests.size(), [&](std::size_t r) {
      const std::size_t i = requestOf[r];
      if (!blobs[r].ok()) {
        out[i] = blobs[r].error();
        return;
      }
      if (!*blobs[r]) {
        out[i] = absentChunk(a);
        return;
      }
      auto decoded = decodeChunk(a, coding, **blobs[r], store_->describe(requests[r].key));
      if (!decoded.ok())
        out[i] = decoded.error();
      else
        out[i] = ChunkData(std::move(decoded).value());
    });
    std::lock_guard lock(mutex_);
    for (std::size_t r = 0; r < requests.size(); ++r) {
      if (!blobs[r].ok()) continue;
      const std::uint64_t id = chunkId(level, chunks[requestOf[r]]);
      (*blobs[r] ? present_ : absent_)[std::size_t(level)].insert(id);
    }
    return out;
  }

  ChunkPresence presence(int level, glm::ivec3 chunk) override {
    std::lock_guard lock(mutex_);
    const std::uint64_t id = chunkId(level, chunk);
    if (absent_.at(std::size_t(level)).count(id)) return ChunkPresence::Absent;
    if (present_.at(std::size_t(level)).count(id)) return ChunkPresence::Present;
    return ChunkPresence::Unknown;
  }

 private:
  std::unique_ptr<ByteStore> store_;
  std::vector<LevelArray> arrays_;
  std::mutex mutex_;
  std::vector<std::unordered_set<std::uint64_t>> absent_, present_;  // per level
  // Shard key -> its index; nullptr: the shard is absent. Read once each.
  std::unordered_map<std::string, std::shared_ptr<const ShardIndex>> shards_;

  std::uint64_t chunkId(int level, glm::ivec3 c) const {
    const glm::ivec3 n = levels_[std::size_t(level)].chunkCount();
    return (std::uint64_t(c.z) * std::uint64_t(n.y) + std::uint64_t(c.y)) * std::uint64_t(n.x) +
           std::uint64_t(c.x);
  }

  static std::uint64_t rawChunkBytes(const LevelArray& a) {
    std::uint64_t n = bytesPerVoxel(a.meta.type);
    for (std::uint64_t c : a.meta.readChunks()) n *= c;
    return n;
  }

  // Chunk coordinates in array order for our chunk c, in units of `unit`
  // (the read chunk shape); non-space dimensions take chunk 0.
  static std::vector<std::uint64_t> arrayCoords(const LevelArray& a, glm::ivec3 c,
                                                const std::vector<std::uint64_t>& unit) {
    std::vector<std::uint64_t> coords(a.meta.shape.size(), 0);
    const auto& read = a.meta.readChunks();
    for (int axis = 0; axis < 3; ++axis)
      if (a.dim[axis] >= 0) {
        const std::size_t d = std::size_t(a.dim[axis]);
        coords[d] = std::uint64_t(c[axis]) * read[d] / unit[d];
      }
    return coords;
  }

  ChunkData absentChunk(const LevelArray& a) const {
    if (a.meta.fill == fill_ || (a.meta.fill != a.meta.fill && fill_ != fill_)) return ChunkData{};
    return ChunkData(a.fillChunk);
  }

  // Sharded arrays: the shard indexes the chunks need (read once per shard),
  // then one range request per stored inner chunk.
  Result<void> locateInShards(int level, std::span<const glm::ivec3> chunks,
                              std::vector<Result<ChunkData>>& out,
                              std::vector<ByteRequest>& requests,
                              std::vector<std::size_t>& requestOf) {
    const LevelArray& a = arrays_[std::size_t(level)];
    const zarr::Sharding& s = *a.meta.sharding;
    const std::size_t n = a.meta.shape.size();
    std::vector<std::uint64_t> perShard(n);
    std::uint64_t innerCount = 1;
    for (std::size_t d = 0; d < n; ++d)
      innerCount *= (perShard[d] = a.meta.chunks[d] / s.innerChunks[d]);
    const std::uint64_t indexBytes =
        innerCount * 16 +
        4 * std::uint64_t(std::count_if(s.index.codecs.begin(), s.index.codecs.end(),
                                        [](const zarr::BytesCodec& c) {
                                          return c.kind == zarr::BytesCodec::Kind::Crc32c;
                                        }));
    std::vector<std::string> keys(chunks.size());
    std::vector<std::string> missing;
    {
      std::lock_guard lock(mutex_);
      for (std::size_t i = 0; i < chunks.size(); ++i) {
        keys[i] = a.prefix + a.meta.chunkKey(arrayCoords(a, chunks[i], a.meta.chunks));
        if (!shards_.count(keys[i]) &&
            std::find(missing.begin(), missing.end(), keys[i]) == missing.end())
          missing.push_back(keys[i]);
      }
    }
    if (!missing.empty()) {
      std::vector<ByteRequest> indexRequests;
      for (const std::string& k : missing) {
        ByteRequest r{k};
        r.offset = 0;
        r.length = indexBytes;
        r.suffix = s.indexAtEnd;
        r.maxBytes = indexBytes;
        indexRequests.push_back(std::move(r));
      }
      auto blobs = store_->fetch(indexRequests);
      for (std::size_t k = 0; k < missing.size(); ++k) {
        if (!blobs[k].ok()) return blobs[k].error();
        std::shared_ptr<const ShardIndex> index;
        if (*blobs[k]) {
          auto decoded = zarr::decodeBytes(s.index.codecs, **blobs[k], std::size_t(innerCount * 16),
                                           store_->describe(missing[k]) + " (shard index)");
          if (!decoded.ok()) return decoded.error();
          auto idx = std::make_shared<ShardIndex>();
          idx->entries.resize(innerCount * 2);
          std::memcpy(idx->entries.data(), decoded->data(), decoded->size());
          if (s.index.bigEndian)
            for (auto& e : idx->entries) e = __builtin_bswap64(e);
          for (std::uint64_t e = 0; e < innerCount; ++e) {
            const std::uint64_t off = idx->entries[2 * e], len = idx->entries[2 * e + 1];
            if (off == kEmptyShardEntry && len == kEmptyShardEntry) continue;
            if (off > ~len || len > maxStoredBytes(rawChunkBytes(a)))
              return badInput(store_->describe(missing[k]),
                              "shard index entry " + std::to_string(e) + " (offset " +
                                  std::to_string(off) + ", " + std::to_string(len) +
                                  " bytes) is out of range");
          }
          index = std::move(idx);
        }
        std::lock_guard lock(mutex_);
        shards_.emplace(missing[k], std::move(index));
      }
    }
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < chunks.size(); ++i) {
      const ShardIndex* index = shards_.at(keys[i]).get();
      if (!index) {
        absent_[std::size_t(level)].insert(chunkId(level, chunks[i]));
        continue;  // out[i] stays "absent"
      }
      // The inner chunk's position in the shard, C order.
      const auto inner = arrayCoords(a, chunks[i], s.innerChunks);
      std::uint64_t e = 0;
      for (std::size_t d = 0; d < n; ++d) e = e * perShard[d] + inner[d] % perShard[d];
      const std::uint64_t off = index->entries[2 * e], len = index->entries[2 * e + 1];
      if (off == kEmptyShardEntry && len == kEmptyShardEntry) {
        absent_[std::size_t(level)].insert(chunkId(level, chunks[i]));
        continue;
      }
      ByteRequest r{keys[i]};
      r.offset = off;
      r.length = len;
      r.maxBytes = len;
      requests.push_back(std::move(r));
      requestOf.push_back(i);
    }
    (void)out;
    return {};
  }

  // Decoded bytes -> our layout (x fastest, native order, full chunk shape).
  Result<std::vector<std::byte>> decodeChunk(const LevelArray& a, const zarr::ChunkCoding& coding,
                                             std::span<const std::byte> stored,
                                             const std::string& where) const {
    const std::uint64_t raw = rawChunkBytes(a);
    auto decoded = zarr::decodeBytes(coding.codecs, stored, std::size_t(raw), where);
    if (!decoded.ok()) return decoded.error();
    const std::vector<std::byte>& src = *decoded;
    const std::size_t vb = bytesPerVoxel(a.meta.type);
    const auto& shape = a.meta.readChunks();
    const std::size_t n = shape.size();
    std::vector<std::uint64_t> stride(n);
    std::uint64_t s = 1;
    for (std::size_t i = n; i-- > 0;) {
      stride[std::size_t(coding.memoryOrder[i])] = s;
      s *= shape[std::size_t(coding.memoryOrder[i])];
    }
    auto strideOf = [&](int axis) {
      return a.dim[axis] < 0 ? 0 : stride[std::size_t(a.dim[axis])];
    };
    const std::uint64_t sx = strideOf(0), sy = strideOf(1), sz = strideOf(2);
    const std::uint64_t nx = a.dimSize(0, shape), ny = a.dimSize(1, shape),
                        nz = a.dimSize(2, shape);
    std::vector<std::byte> out(std::size_t(nx * ny * nz) * vb);
    const bool swap = coding.bigEndian && vb > 1;
    std::byte* dst = out.data();
    for (std::uint64_t z = 0; z < nz; ++z)
      for (std::uint64_t y = 0; y < ny; ++y) {
        const std::byte* row = src.data() + (z * sz + y * sy) * vb;
        if (sx == 1 && !swap) {
          std::memcpy(dst, row, std::size_t(nx) * vb);
          dst += nx * vb;
          continue;
        }
        for (std::uint64_t x = 0; x < nx; ++x, dst += vb) {
          const std::byte* v = row + x * sx * vb;
          if (swap)
            for (std::size_t b = 0; b < vb; ++b) dst[b] = v[vb - 1 - b];
          else
            std::memcpy(dst, v, vb);
        }
      }
    return out;
  }
#undef TV_TRY_VEC
};

// Finds the array dimensions of x, y and z from axis names (OME axes or v3
// dimension_names), else the last three dimensions are z, y, x.
Result<void> mapAxes(LevelArray& a, const std::vector<std::string>& names,
                     const std::string& where) {
  const std::size_t n = a.meta.shape.size();
  if (names.size() == n) {
    const char* axisNames[3] = {"x", "y", "z"};
    for (int axis = 0; axis < 3; ++axis)
      for (std::size_t d = 0; d < n; ++d)
        if (names[d] == axisNames[axis]) a.dim[axis] = int(d);
    if (a.dim[0] >= 0 && a.dim[1] >= 0) return {};
    if (std::count(names.begin(), names.end(), std::string()) != std::ptrdiff_t(n))
      return badInput(where, "the axes have no x and y");
  }
  if (n < 2) return badInput(where, "a 1-D array is not a volume");
  a.dim[0] = int(n - 1);
  a.dim[1] = int(n - 2);
  a.dim[2] = n >= 3 ? int(n - 3) : -1;
  return {};
}

Result<LevelArray> openArray(ByteStore& store, const std::string& prefix,
                             const SourceOptions& options) {
  LevelArray a;
  a.prefix = prefix;
  auto v3 = readJson(store, prefix + "zarr.json");
  if (!v3.ok()) return v3.error();
  std::string where = store.describe(prefix + "zarr.json");
  Result<zarr::ArrayMeta> meta = badInput(where, "");
  if (*v3) {
    meta = zarr::parseArrayMeta(**v3, 3, where);
  } else {
    auto v2 = readJson(store, prefix + ".zarray");
    if (!v2.ok()) return v2.error();
    where = store.describe(prefix + ".zarray");
    if (!*v2) return badInput(store.describe(prefix), "no zarr.json or .zarray: not a Zarr array");
    meta = zarr::parseArrayMeta(**v2, 2, where);
  }
  if (!meta.ok()) return meta.error();
  a.meta = std::move(meta).value();
  std::uint64_t raw = bytesPerVoxel(a.meta.type);
  for (std::uint64_t c : a.meta.readChunks()) {
    raw *= c;
    if (raw > options.maxChunkBytes)
      return Error{ErrorCode::Unsupported, where,
                   "a chunk is larger than the limit of " +
                       std::to_string(options.maxChunkBytes >> 20) + " MiB"};
  }
  if (a.meta.type != VoxelType::F32 &&
      !(a.meta.fill == std::floor(a.meta.fill) && std::isfinite(a.meta.fill)))
    return badInput(where, "fill_value is not an integer for an integer data type");
  return a;
}

SourceLevel levelGeometry(const LevelArray& a, const std::vector<double>& scale,
                          const std::vector<double>& translation, const std::vector<double>& toMm) {
  SourceLevel l;
  for (int axis = 0; axis < 3; ++axis) {
    const int d = a.dim[axis];
    l.dims[axis] = int(a.dimSize(axis, a.meta.shape));
    l.chunk[axis] = int(a.dimSize(axis, a.meta.readChunks()));
    if (d >= 0 && !scale.empty()) {
      l.spacing[axis] = scale[std::size_t(d)] * toMm[std::size_t(d)];
      l.origin[axis] = translation[std::size_t(d)] * toMm[std::size_t(d)];
    }
  }
  return l;
}

void makeFillChunk(LevelArray& a) {
  const SourceLevel l = levelGeometry(a, {}, {}, {});
  Volume one(l.chunk, a.meta.type);
  for (int z = 0; z < l.chunk.z; ++z)
    for (int y = 0; y < l.chunk.y; ++y)
      for (int x = 0; x < l.chunk.x; ++x) one.setVoxel(x, y, z, a.meta.fill);
  a.fillChunk.assign(one.bytes().begin(), one.bytes().end());
}

}  // namespace

bool looksLikeZarr(const std::string& pathOrUrl) {
  if (isHttpUrl(pathOrUrl)) return true;
  std::error_code ec;
  const std::filesystem::path p(pathOrUrl);
  if (!std::filesystem::is_directory(p, ec)) return false;
  for (const char* marker : {"zarr.json", ".zarray", ".zgroup", ".zattrs"})
    if (std::filesystem::exists(p / marker, ec)) return true;
  return false;
}

Result<std::unique_ptr<VolumeSource>> openZarr(const std::string& pathOrUrl,
                                               const SourceOptions& options) {
  std::unique_ptr<ByteStore> store;
  if (isHttpUrl(pathOrUrl)) {
    auto http = openHttpStore(pathOrUrl);
    if (!http.ok()) return http.error();
    store = std::move(http).value();
    if (!options.cacheDir.empty()) {
      auto cached = openDiskCache(std::move(store), options.cacheDir, options.cacheDirBytes);
      if (!cached.ok()) return cached.error();
      store = std::move(cached).value();
    }
  } else {
    store = openFolderStore(pathOrUrl);
  }
  const std::string where = pathOrUrl;
  ReadAhead ahead(*store);

  std::vector<LevelArray> arrays;
  std::vector<SourceLevel> levels;
  std::string format;
  // The root: a group with OME multiscales, or a bare array.
  std::optional<json> attrs;
  int zarrFormat = 0;
  bool bareArray = false;
  auto root3 = readJson(*store, "zarr.json");
  if (!root3.ok()) return root3.error();
  if (*root3) {
    const json& j = **root3;
    zarrFormat = 3;
    const std::string node = j.is_object() && j.contains("node_type") && j["node_type"].is_string()
                                 ? j["node_type"].get<std::string>()
                                 : "";
    if (node == "array") {
      bareArray = true;
      ahead.keep("zarr.json", jsonBlob(j));
    }
    else if (node == "group")
      attrs = j.contains("attributes") ? j["attributes"] : json::object();
    else
      return badInput(store->describe("zarr.json"), "node_type is neither group nor array");
  } else {
    auto zarray = readJson(*store, ".zarray");
    if (!zarray.ok()) return zarray.error();
    zarrFormat = 2;
    // A bare array's metadata was just read (and v3's is absent).
    if (*zarray) {
      ahead.keep(".zarray", jsonBlob(**zarray));
      ahead.keep("zarr.json", Blob{});
    }
    if (*zarray) {
      bareArray = true;
    } else {
      auto zattrs = readJson(*store, ".zattrs");
      if (!zattrs.ok()) return zattrs.error();
      if (!*zattrs) return badInput(where, "no zarr.json, .zarray or .zattrs: not a Zarr store");
      attrs = std::move(*zattrs);
    }
  }
  if (bareArray) {
    auto a = openArray(ahead, "", options);
    if (!a.ok()) return a.error();
    TV_TRY(mapAxes(*a, a->meta.dimensionNames, where));
    levels.push_back(levelGeometry(*a, {}, {}, {}));
    arrays.push_back(std::move(a).value());
    format = "zarr v" + std::to_string(zarrFormat) + " array";
  } else {
    auto image = zarr::parseOmeMultiscales(
        *attrs, store->describe(zarrFormat == 3 ? "zarr.json" : ".zattrs"));
    if (!image.ok()) return image.error();
    if (!*image) return badInput(where, "the group has no OME-NGFF multiscales");
    const zarr::OmeImage& ome = **image;
    // Every level's metadata in one parallel fetch.
    // (v2: also the zarr.json openArray tries first, absent.)
    std::vector<std::string> keys;
    for (const zarr::OmeLevel& ol : ome.levels) {
      keys.push_back(ol.path + "/zarr.json");
      if (zarrFormat == 2) keys.push_back(ol.path + "/.zarray");
    }
    ahead.readAhead(keys);
    for (const zarr::OmeLevel& ol : ome.levels) {
      auto a = openArray(ahead, ol.path + "/", options);
      if (!a.ok()) return a.error();
      if (a->meta.shape.size() != ome.axisNames.size())
        return badInput(store->describe(ol.path), "the array has " +
                                                      std::to_string(a->meta.shape.size()) +
                                                      " dimensions, the multiscales axes " +
                                                      std::to_string(ome.axisNames.size()));
      if (!arrays.empty() && a->meta.type != arrays.front().meta.type)
        return badInput(store->describe(ol.path), "levels of different data types");
      TV_TRY(mapAxes(*a, ome.axisNames, where));
      levels.push_back(levelGeometry(*a, ol.scale, ol.translation, ome.toMm));
      arrays.push_back(std::move(a).value());
    }
    format = zarrFormat == 3 ? "ome-zarr v3 (ngff 0.5)" : "ome-zarr v2 (ngff 0.4)";
  }
  for (auto& a : arrays) makeFillChunk(a);
  return std::unique_ptr<VolumeSource>(std::make_unique<ZarrSource>(
      std::move(store), std::move(arrays), pathOrUrl, format, std::move(levels)));
}

}  // namespace thinvol::source
