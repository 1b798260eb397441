#include "scene/ZarrWriter.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <future>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "ZarrCodecs.hpp"
#include "ZarrPyramid.hpp"
#include "ZarrWriterMetadata.hpp"
#include "scene/AtomicFile.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol {

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::byte>;

static_assert(std::endian::native == std::endian::little,
              "voxels are stored as they lie in memory, which must be little endian");

constexpr int kMaxChunk = 512;  // 512^3 float32 = 512 MiB, within blosc's 2 GiB limit
constexpr int kMaxLevels = 32;
constexpr int kMaxShards = 64;
constexpr std::uint64_t kNoChunk = ~std::uint64_t(0);  // sharding index: absent inner chunk

bool allZero(std::span<const std::byte> b) {
  std::size_t i = 0;
  for (; i + 8 <= b.size(); i += 8)
    if (std::uint64_t w; std::memcpy(&w, b.data() + i, 8), w != 0) return false;
  for (; i < b.size(); ++i)
    if (b[i] != std::byte{0}) return false;
  return true;
}

Result<void> appendFile(const fs::path& p, std::span<const std::byte> bytes, const char* mode) {
  std::FILE* f = std::fopen(p.c_str(), mode);
  if (!f) return ioError(p.string(), std::string("cannot write: ") + std::strerror(errno));
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const int saved = errno;
  if (std::fclose(f) != 0 || !ok)
    return ioError(p.string(), std::string("cannot write: ") + std::strerror(ok ? errno : saved));
  return {};
}

Result<void> renameInto(const fs::path& tmp, const fs::path& p) {
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) return ioError(p.string(), "cannot rename: " + ec.message());
  return {};
}

fs::path tmpOf(const fs::path& p) {
  fs::path t = p;
  t += ".tmp";
  return t;
}

// Runs f(index, scratch) for index in [0, n) on `threads` threads (this one
// included); the first error wins, an exception is rethrown here.
template <class F>
Result<void> parallelFor(int n, int threads, F&& f) {
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  std::mutex m;
  std::optional<Error> error;
  std::exception_ptr exception;
  auto work = [&] {
    Bytes scratch;
    try {
      while (!stop.load()) {
        const int i = next.fetch_add(1);
        if (i >= n) break;
        Result<void> r = f(i, scratch);
        if (!r.ok()) {
          std::lock_guard lock(m);
          if (!error) error = r.error();
          stop = true;
        }
      }
    } catch (...) {
      std::lock_guard lock(m);
      if (!exception) exception = std::current_exception();
      stop = true;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (exception) std::rethrow_exception(exception);
  if (error) return *error;
  return {};
}

struct Shard {
  fs::path path;
  std::uint64_t size = 0;
  std::vector<std::uint64_t> index;  // (offset, nbytes) per inner chunk, C order
};

struct LevelState {
  ZarrLevelInfo info;
  glm::ivec3 chunkCount{0}, shardChunks{0};  // shardChunks 0: unsharded
  std::size_t sliceBytes = 0;
  Bytes slab;  // up to chunk.z slices
  int slabZ0 = 0, filled = 0;
  Bytes carry;  // a slice waiting for its partner in the z pair
  bool hasCarry = false;
  std::map<std::pair<int, int>, Shard> shards;  // the open shards of the current shard row
};

class StoreWriter {
 public:
  StoreWriter(VolumeSource& in, const fs::path& out, const ZarrWriteOptions& o,
              const ZarrProgress& progress)
      : in_(in),
        out_(out),
        o_(o),
        progress_(progress),
        type_(in.type()),
        vb_(bytesPerVoxel(in.type())),
        codecs_(zarr::chunkCodecs(o.codec, in.type())) {
    threads_ = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    budget_ = o.memoryBudget > 0 ? o.memoryBudget : defaultMemoryBudget();
  }

  Result<ZarrWriteStats> run() {
    TV_TRY(plan());
    for (std::size_t l = 0; l < levels_.size(); ++l) {
      const fs::path dir = out_ / std::to_string(l);
      TV_TRY(ensureDir(dir));
      const auto [file, text] =
          zarr::arrayMetadata(levels_[l].info, type_, o_.codec, o_.zarrFormat);
      TV_TRY(writeBytesAtomically(dir / file, text.data(), text.size()));
    }
    if (tiled_) {
      TV_TRY(writeTiled());
    } else {
      TV_TRY(readLevel0());
      for (const LevelState& l : levels_)
        CHECK(l.slabZ0 == l.info.dims.z && l.filled == 0 && l.shards.empty());
    }
    stats_.tiled = tiled_;
    std::string name = o_.name.empty() ? fs::path(in_.name()).filename().string() : o_.name;
    for (const auto& [file, text] :
         zarr::groupMetadata(stats_.levels, o_.zarrFormat, name.empty() ? "image" : name))
      TV_TRY(writeBytesAtomically(out_ / file, text.data(), text.size()));
    stats_.chunksWritten = written_;
    stats_.chunksSkipped = skipped_;
    stats_.bytesWritten = bytes_;
    if (progress_) progress_(1.0);
    return stats_;
  }

 private:
  VolumeSource& in_;
  fs::path out_;
  ZarrWriteOptions o_;
  const ZarrProgress& progress_;
  VoxelType type_;
  std::size_t vb_;
  std::vector<zarr::BytesCodec> codecs_;
  int threads_ = 1;
  std::uint64_t budget_ = 0;
  bool tiled_ = false;
  std::vector<LevelState> levels_;
  ZarrWriteStats stats_;
  std::atomic<std::uint64_t> written_{0}, skipped_{0}, bytes_{0};
  std::uint64_t doneVoxels_ = 0, totalVoxels_ = 0;
  std::mutex dirMutex_;
  std::set<fs::path> dirs_;

  Result<void> ensureDir(const fs::path& dir) {
    std::lock_guard lock(dirMutex_);
    if (dirs_.count(dir)) return {};
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) return ioError(dir.string(), "cannot create folder: " + ec.message());
    dirs_.insert(dir);
    return {};
  }

  Result<void> plan() {
    const SourceLevel& src = in_.level(0);
    double offIdentity = 0.0;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r)
        offIdentity = std::max(offIdentity, std::abs(src.direction[c][r] - (c == r ? 1.0 : 0.0)));
    if (offIdentity > 1e-9)
      stats_.notes.push_back(
          "the direction is not the identity; OME-NGFF has no direction, so the store is "
          "axis-aligned with the source's origin and spacing");
    glm::ivec3 dims = src.dims, factor(1);
    const int wanted = o_.levels > 0 ? o_.levels : kMaxLevels;
    const std::uint64_t budget = budget_;
    while (int(levels_.size()) < wanted) {
      LevelState l;
      l.info.dims = dims;
      l.info.chunk = glm::min(glm::ivec3(o_.chunk), dims);
      l.chunkCount = (dims + l.info.chunk - 1) / l.info.chunk;
      if (o_.shards > 0) {
        l.shardChunks = glm::min(glm::ivec3(o_.shards), l.chunkCount);
        l.info.shard = l.shardChunks * l.info.chunk;
      }
      l.info.scale = src.spacing * glm::dvec3(factor);
      l.info.translation = src.origin + (glm::dvec3(factor) - 1.0) * 0.5 * src.spacing;
      l.sliceBytes = std::size_t(dims.x) * dims.y * vb_;
      totalVoxels_ += std::uint64_t(dims.x) * dims.y * dims.z;
      if (levels_.empty() && 3 * std::uint64_t(l.sliceBytes) * l.info.chunk.z > budget) {
        if (o_.shards > 0)
          return Error{ErrorCode::Unsupported, in_.name(),
                       "a slab of " + std::to_string((l.sliceBytes * l.info.chunk.z) >> 20) +
                           " MiB (one chunk row) does not fit the memory budget, and sharded "
                           "stores are written a slab at a time; write it unsharded or use a "
                           "smaller chunk"};
        tiled_ = true;  // unsharded: in tiles (writeTiled)
      }
      stats_.levels.push_back(l.info);
      levels_.push_back(std::move(l));
      if (o_.levels == 0 && std::max({dims.x, dims.y, dims.z}) <= o_.chunk) break;
      if (dims == glm::ivec3(1)) {
        if (o_.levels > int(levels_.size()))
          stats_.notes.push_back("only " + std::to_string(levels_.size()) +
                                 " levels: the last one is a single voxel");
        break;
      }
      for (int a = 0; a < 3; ++a)
        if (dims[a] > 1) {
          dims[a] = (dims[a] + 1) / 2;
          factor[a] *= 2;
        }
    }
    return {};
  }

  // Level 0, one slab of chunk depth at a time; the next slab is read while
  // this one is encoded.
  Result<void> readLevel0() {
    LevelState& l0 = levels_[0];
    const glm::ivec3 dims = l0.info.dims;
    const int depth = l0.info.chunk.z;
    auto read = [this, dims, depth](int z0, Bytes& buf) -> Result<void> {
      const int d = std::min(depth, dims.z - z0);
      buf.resize(std::size_t(d) * std::size_t(dims.x) * dims.y * vb_);
      return in_.readBox(0, glm::ivec3(0, 0, z0), glm::ivec3(dims.x, dims.y, z0 + d), buf);
    };
    Bytes current, next;
    TV_TRY(read(0, current));
    for (int z0 = 0; z0 < dims.z; z0 += depth) {
      std::future<Result<void>> ahead;
      if (z0 + depth < dims.z)
        ahead = std::async(std::launch::async, read, z0 + depth, std::ref(next));
      l0.slab.swap(current);
      l0.filled = std::min(depth, dims.z - z0);
      stats_.bytesRead += l0.slab.size();
      Result<void> r = flushSlab(0);
      Result<void> a = ahead.valid() ? ahead.get() : Result<void>();
      TV_TRY(r);
      TV_TRY(a);
      l0.slab.swap(current);
      current.swap(next);
    }
    return {};
  }

  Result<void> pushSlices(std::size_t li, const std::byte* data, int count) {
    LevelState& l = levels_[li];
    l.slab.resize(std::size_t(l.info.chunk.z) * l.sliceBytes);
    for (int s = 0; s < count; ++s) {
      std::memcpy(l.slab.data() + std::size_t(l.filled) * l.sliceBytes, data + s * l.sliceBytes,
                  l.sliceBytes);
      ++l.filled;
      if (l.filled == l.info.chunk.z || l.slabZ0 + l.filled == l.info.dims.z) TV_TRY(flushSlab(li));
    }
    return {};
  }

  // Writes the chunks of a full slab, then hands its slices, paired in z, to
  // the next level.
  Result<void> flushSlab(std::size_t li) {
    if (o_.cancel && o_.cancel->load()) return ioError(out_.string(), "interrupted");
    TV_TRY(writeSlabChunks(li));
    LevelState& l = levels_[li];
    doneVoxels_ += std::uint64_t(l.filled) * l.info.dims.x * l.info.dims.y;
    if (progress_) progress_(0.99 * double(doneVoxels_) / double(totalVoxels_));
    if (li + 1 < levels_.size()) {
      const bool last = l.slabZ0 + l.filled == l.info.dims.z;
      std::vector<const std::byte*> slices;
      if (l.hasCarry) slices.push_back(l.carry.data());
      for (int s = 0; s < l.filled; ++s) slices.push_back(l.slab.data() + s * l.sliceBytes);
      const std::size_t pairs = slices.size() / 2;
      const bool odd = slices.size() % 2 == 1;
      const std::size_t coarseSlices = pairs + (odd && last ? 1 : 0);
      const std::size_t coarseBytes = levels_[li + 1].sliceBytes;
      Bytes coarse(coarseSlices * coarseBytes);
      const glm::ivec2 fine(l.info.dims.x, l.info.dims.y);
      for (std::size_t p = 0; p < coarseSlices; ++p) {
        const std::byte* a = slices[2 * p];
        const std::byte* b = 2 * p + 1 < slices.size() ? slices[2 * p + 1] : a;
        zarr::meanOfSlices(type_, a, b, fine, coarse.data() + p * coarseBytes);
      }
      l.hasCarry = odd && !last;
      if (l.hasCarry) l.carry.assign(slices.back(), slices.back() + l.sliceBytes);
      l.slabZ0 += l.filled;
      l.filled = 0;
      return pushSlices(li + 1, coarse.data(), int(coarseSlices));
    }
    l.slabZ0 += l.filled;
    l.filled = 0;
    return {};
  }

  // The tile of a level: chunk-depth boxes of whole rows (a band of chunk
  // rows) where a band fits a quarter of the budget, else of chunk columns;
  // coarser levels also hold the 8x larger box of the level above.
  glm::ivec2 tileOf(std::size_t li) const {
    const ZarrLevelInfo& info = levels_[li].info;
    const std::uint64_t factor = li == 0 ? 1 : 9;
    const std::uint64_t voxels = std::max<std::uint64_t>(
        budget_ / (4 * factor * vb_ * std::uint64_t(info.chunk.z)), 1);
    const glm::ivec2 c(info.chunk.x, info.chunk.y);
    const glm::ivec2 whole = (glm::ivec2(info.dims.x, info.dims.y) + c - 1) / c * c;
    glm::ivec2 t;
    if (std::uint64_t(whole.x) * std::uint64_t(c.y) <= voxels) {
      t.x = whole.x;
      t.y = int(std::min<std::uint64_t>(whole.y, voxels / std::uint64_t(whole.x) / c.y * c.y));
    } else {
      t.y = c.y;
      t.x = int(std::max<std::uint64_t>(c.x, voxels / std::uint64_t(c.y) / c.x * c.x));
    }
    return glm::max(t, c);
  }

  // Tiled order: level 0 from the source, every coarser level from the level
  // above as written (read back from this store), a tile at a time.
  Result<void> writeTiled() {
    for (std::size_t li = 0; li < levels_.size(); ++li) {
      std::unique_ptr<VolumeSource> above;
      if (li > 0) {
        SourceOptions so;
        auto s = openVolumeSource((out_ / std::to_string(li - 1)).string(), so);
        if (!s.ok()) return s.error();
        above = std::move(s).value();
      }
      const ZarrLevelInfo& info = levels_[li].info;
      const glm::ivec2 tile = tileOf(li);
      Bytes box, fine;
      for (int z0 = 0; z0 < info.dims.z; z0 += info.chunk.z)
        for (int y0 = 0; y0 < info.dims.y; y0 += tile.y)
          for (int x0 = 0; x0 < info.dims.x; x0 += tile.x) {
            if (o_.cancel && o_.cancel->load()) return ioError(out_.string(), "interrupted");
            const glm::ivec3 lo(x0, y0, z0);
            const glm::ivec3 hi = glm::min(lo + glm::ivec3(tile, info.chunk.z), info.dims);
            const glm::ivec3 size = hi - lo;
            const std::uint64_t n = std::uint64_t(size.x) * size.y * size.z;
            box.resize(n * vb_);
            if (li == 0) {
              TV_TRY(in_.readBox(0, lo, hi, box));
              stats_.bytesRead += box.size();
            } else {
              const glm::ivec3 fineDims = levels_[li - 1].info.dims;
              const glm::ivec3 flo = 2 * lo, fhi = glm::min(2 * hi, fineDims);
              const glm::ivec3 fs = fhi - flo;
              fine.resize(std::size_t(fs.x) * fs.y * fs.z * vb_);
              TV_TRY(above->readBox(0, flo, fhi, fine));
              zarr::meanOfBox(type_, fine.data(), fineDims, lo, hi, box.data());
            }
            TV_TRY(writeBoxChunks(li, lo, hi, box));
            doneVoxels_ += n;
            if (progress_) progress_(0.99 * double(doneVoxels_) / double(totalVoxels_));
          }
    }
    return {};
  }

  // The chunks of a box that starts on chunk boundaries (unsharded).
  Result<void> writeBoxChunks(std::size_t li, glm::ivec3 lo, glm::ivec3 hi, const Bytes& box) {
    const ZarrLevelInfo& info = levels_[li].info;
    const glm::ivec3 size = hi - lo;
    const glm::ivec3 c0 = lo / info.chunk, count = (size + info.chunk - 1) / info.chunk;
    const std::size_t chunkBytes = std::size_t(info.chunk.x) * info.chunk.y * info.chunk.z * vb_;
    return parallelFor(count.x * count.y * count.z, threads_, [&](int idx, Bytes& buf) -> Result<void> {
      const glm::ivec3 k(idx % count.x, idx / count.x % count.y, idx / (count.x * count.y));
      const glm::ivec3 c = c0 + k;
      const glm::ivec3 a = c * info.chunk - lo;  // in the box
      const glm::ivec3 e = glm::min(info.chunk, size - a);
      buf.assign(chunkBytes, std::byte{0});
      for (int z = 0; z < e.z; ++z)
        for (int y = 0; y < e.y; ++y)
          std::memcpy(buf.data() + (std::size_t(z) * info.chunk.y + y) * info.chunk.x * vb_,
                      box.data() + ((std::size_t(a.z + z) * size.y + (a.y + y)) * size.x + a.x) * vb_,
                      std::size_t(e.x) * vb_);
      if (allZero(buf)) {
        ++skipped_;
        return {};
      }
      Bytes enc = zarr::encodeBytes(codecs_, buf);
      ++written_;
      const fs::path p = chunkPath(li, c);
      TV_TRY(ensureDir(p.parent_path()));
      TV_TRY(appendFile(tmpOf(p), enc, "wb"));
      bytes_ += enc.size();
      return renameInto(tmpOf(p), p);
    });
  }

  fs::path chunkPath(std::size_t li, glm::ivec3 c) const {
    fs::path p = out_ / std::to_string(li);
    if (o_.zarrFormat == 3) p /= "c";
    return p / std::to_string(c.z) / std::to_string(c.y) / std::to_string(c.x);
  }

  Result<void> writeSlabChunks(std::size_t li) {
    LevelState& l = levels_[li];
    const ZarrLevelInfo& info = l.info;
    const int cz = l.slabZ0 / info.chunk.z;
    const int n = l.chunkCount.x * l.chunkCount.y;
    const bool sharded = l.shardChunks.x > 0;
    std::vector<Bytes> encoded(sharded ? std::size_t(n) : 0);
    const std::size_t chunkBytes = std::size_t(info.chunk.x) * info.chunk.y * info.chunk.z * vb_;
    TV_TRY(parallelFor(n, threads_, [&](int idx, Bytes& buf) -> Result<void> {
      const glm::ivec3 c(idx % l.chunkCount.x, idx / l.chunkCount.x, cz);
      buf.assign(chunkBytes, std::byte{0});
      const int x0 = c.x * info.chunk.x, y0 = c.y * info.chunk.y;
      const std::size_t run = std::size_t(std::min(info.chunk.x, info.dims.x - x0)) * vb_;
      const int rows = std::min(info.chunk.y, info.dims.y - y0);
      for (int z = 0; z < l.filled; ++z)
        for (int y = 0; y < rows; ++y)
          std::memcpy(
              buf.data() + (std::size_t(z) * info.chunk.y + y) * info.chunk.x * vb_,
              l.slab.data() + z * l.sliceBytes + (std::size_t(y0 + y) * info.dims.x + x0) * vb_,
              run);
      if (allZero(buf)) {
        ++skipped_;
        return {};
      }
      Bytes enc = zarr::encodeBytes(codecs_, buf);
      ++written_;
      if (sharded) {
        encoded[std::size_t(idx)] = std::move(enc);
        return {};
      }
      const fs::path p = chunkPath(li, c);
      TV_TRY(ensureDir(p.parent_path()));
      TV_TRY(appendFile(tmpOf(p), enc, "wb"));
      bytes_ += enc.size();
      return renameInto(tmpOf(p), p);
    }));
    if (!sharded) return {};
    const glm::ivec3 s = l.shardChunks;
    for (int idx = 0; idx < n; ++idx) {
      Bytes& enc = encoded[std::size_t(idx)];
      if (enc.empty()) continue;
      const glm::ivec3 c(idx % l.chunkCount.x, idx / l.chunkCount.x, cz);
      auto [it, fresh] = l.shards.try_emplace({c.x / s.x, c.y / s.y});
      Shard& shard = it->second;
      if (fresh) {
        shard.path = chunkPath(li, c / s);
        shard.index.assign(2 * std::size_t(s.x) * s.y * s.z, kNoChunk);
        TV_TRY(ensureDir(shard.path.parent_path()));
      }
      const glm::ivec3 inner = c % s;
      const std::size_t at = 2 * ((std::size_t(inner.z) * s.y + inner.y) * s.x + inner.x);
      TV_TRY(appendFile(tmpOf(shard.path), enc, fresh ? "wb" : "ab"));
      shard.index[at] = shard.size;
      shard.index[at + 1] = enc.size();
      shard.size += enc.size();
      enc = Bytes();
    }
    if ((cz + 1) % s.z == 0 || cz + 1 == l.chunkCount.z) {
      for (auto& [key, shard] : l.shards) TV_TRY(finishShard(shard));
      l.shards.clear();
    }
    return {};
  }

  // Appends the index (little-endian u64 pairs, then its crc32c) and renames.
  Result<void> finishShard(const Shard& shard) {
    Bytes index(shard.index.size() * 8);
    std::memcpy(index.data(), shard.index.data(), index.size());
    static const zarr::BytesCodec crc{zarr::BytesCodec::Kind::Crc32c};
    index = zarr::encodeBytes(std::span(&crc, 1), index);
    TV_TRY(appendFile(tmpOf(shard.path), index, "ab"));
    bytes_ += shard.size + index.size();
    ++stats_.shardsWritten;
    return renameInto(tmpOf(shard.path), shard.path);
  }
};

}  // namespace

std::optional<ZarrCodecChoice> parseZarrCodec(std::string_view text) {
  for (ZarrCodecChoice c : {ZarrCodecChoice::None, ZarrCodecChoice::BloscLz4,
                            ZarrCodecChoice::BloscZstd, ZarrCodecChoice::Zstd})
    if (toString(c) == text) return c;
  return std::nullopt;
}

std::string_view toString(ZarrCodecChoice codec) {
  switch (codec) {
    case ZarrCodecChoice::None:
      return "none";
    case ZarrCodecChoice::BloscLz4:
      return "blosc-lz4";
    case ZarrCodecChoice::BloscZstd:
      return "blosc-zstd";
    case ZarrCodecChoice::Zstd:
      return "zstd";
  }
  return "none";
}

Result<ZarrWriteStats> writeOmeZarr(VolumeSource& in, const fs::path& out,
                                    const ZarrWriteOptions& options, const ZarrProgress& progress) {
  const std::string where = out.string();
  if (options.chunk < 1 || options.chunk > kMaxChunk)
    return badInput(where, "chunk must be 1.." + std::to_string(kMaxChunk) + " voxels");
  if (options.levels < 0 || options.levels > kMaxLevels)
    return badInput(where, "levels must be 0.." + std::to_string(kMaxLevels));
  if (options.zarrFormat != 2 && options.zarrFormat != 3)
    return badInput(where, "zarr format must be 2 or 3");
  if (options.shards < 0 || options.shards > kMaxShards)
    return badInput(where, "shards must be 0.." + std::to_string(kMaxShards) + " chunks");
  if (options.shards > 0 && options.zarrFormat != 3)
    return badInput(where, "shards need zarr format 3");
  if (in.levelCount() < 1 || glm::any(glm::lessThan(in.level(0).dims, glm::ivec3(1))))
    return badInput(in.name(), "the volume is empty");
  std::error_code ec;
  if (fs::exists(out, ec) && !(fs::is_directory(out, ec) && fs::is_empty(out, ec)))
    return badInput(where, "exists and is not an empty folder");
  StoreWriter writer(in, out, options, progress);
  return writer.run();
}

}  // namespace thinvol
