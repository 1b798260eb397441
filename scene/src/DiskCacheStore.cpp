// A size-limited disk cache in front of a remote store (`--cache-dir`):
// every answer (an object, a range, or "absent") is kept as one file named
// by a hash of the store's URL of the key and the range, written to a
// temporary name and renamed (never half written). A file holds a header
// (magic, payload length, CRC-32 of the payload) before the bytes; one that
// does not check out is removed and fetched again. Past the size limit the
// least recently used files go (mtime, renewed on every hit).
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdio>

#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>

#include "scene/ByteStore.hpp"

namespace thinvol {
namespace {

namespace fs = std::filesystem;

constexpr char kMagic[8] = {'T', 'V', 'C', 'A', 'C', 'H', 'E', '1'};
struct Header {
  char magic[8];
  std::uint64_t length;  // payload bytes; kAbsentLength: the object does not exist
  std::uint32_t crc;
  std::uint32_t pad;
};
constexpr std::uint64_t kAbsentLength = ~std::uint64_t(0);

// FNV-1a, 64 bits, of the text (two passes with different seeds: 128 bits
// of name, so distinct requests do not collide in practice).
std::string nameOf(const std::string& text) {
  auto fnv = [&](std::uint64_t h) {
    for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
    return h;
  };
  char buf[40];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", (unsigned long long)fnv(14695981039346656037ull),
                (unsigned long long)fnv(0x9e3779b97f4a7c15ull));
  return buf;
}

std::uint32_t crcOf(const std::byte* p, std::size_t n) {
  uLong c = crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const uInt part = uInt(std::min<std::size_t>(n, 1u << 30));
    c = crc32(c, reinterpret_cast<const Bytef*>(p), part);
    p += part;
    n -= part;
  }
  return std::uint32_t(c);
}

class DiskCacheStore final : public ByteStore {
 public:
  DiskCacheStore(std::unique_ptr<ByteStore> inner, fs::path dir, std::uint64_t maxBytes)
      : inner_(std::move(inner)), dir_(std::move(dir)), maxBytes_(maxBytes) {
    // What is there already, oldest first for eviction.
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir_, ec)) {
      if (!e.is_regular_file(ec) || e.path().extension() != ".tvc") continue;
      struct stat st {};
      if (::stat(e.path().c_str(), &st) != 0) continue;
      files_[e.path().filename().string()] = {std::uint64_t(st.st_size), stampOf(st)};
      total_ += std::uint64_t(st.st_size);
    }
    evictLocked();
  }

  std::vector<Result<Blob>> fetch(std::span<const ByteRequest> requests) override {
    std::vector<Result<Blob>> out(requests.size(), Result<Blob>(Blob{}));
    std::vector<ByteRequest> missing;
    std::vector<std::size_t> where;
    for (std::size_t i = 0; i < requests.size(); ++i) {
      if (auto hit = lookup(requests[i])) {
        out[i] = std::move(*hit);
      } else {
        missing.push_back(requests[i]);
        where.push_back(i);
      }
    }
    if (missing.empty()) return out;
    auto fetched = inner_->fetch(missing);
    for (std::size_t k = 0; k < missing.size(); ++k) {
      if (fetched[k].ok()) store(missing[k], *fetched[k]);
      out[where[k]] = std::move(fetched[k]);
    }
    return out;
  }

  std::string describe(std::string_view key) const override { return inner_->describe(key); }

 private:
  struct FileInfo {
    std::uint64_t bytes = 0;
    std::uint64_t stamp = 0;  // mtime, ns
  };
  std::unique_ptr<ByteStore> inner_;
  fs::path dir_;
  std::uint64_t maxBytes_;
  std::mutex mutex_;
  std::map<std::string, FileInfo> files_;
  std::uint64_t total_ = 0;
  std::atomic<std::uint64_t> tmpCounter_{0};

  static std::uint64_t stampOf(const struct stat& st) {
    return std::uint64_t(st.st_mtim.tv_sec) * 1000000000ull + std::uint64_t(st.st_mtim.tv_nsec);
  }

  std::string fileName(const ByteRequest& r) const {
    return nameOf(inner_->describe(r.key) + "\n" + std::to_string(r.offset) + "\n" +
                  std::to_string(r.length) + (r.suffix ? "s" : "")) +
           ".tvc";
  }

  // A checked hit, or nullopt (a miss, or a file that does not check out:
  // removed).
  std::optional<Blob> lookup(const ByteRequest& r) {
    const std::string name = fileName(r);
    const fs::path path = dir_ / name;
    {
      std::lock_guard lock(mutex_);
      if (!files_.count(name)) return std::nullopt;
    }
    std::ifstream f(path, std::ios::binary);
    Header h{};
    std::optional<Blob> result;
    if (f.read(reinterpret_cast<char*>(&h), sizeof h) &&
        std::memcmp(h.magic, kMagic, sizeof kMagic) == 0) {
      if (h.length == kAbsentLength) {
        result = Blob{};
      } else if (h.length <= r.maxBytes) {
        std::vector<std::byte> bytes(h.length);
        if (f.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(h.length)) &&
            f.peek() == std::ifstream::traits_type::eof() &&
            crcOf(bytes.data(), bytes.size()) == h.crc)
          result = Blob(std::move(bytes));
      }
    }
    std::lock_guard lock(mutex_);
    if (!result) {  // damaged or foreign: fetched again
      forgetLocked(name);
      std::error_code ec;
      fs::remove(path, ec);
      return std::nullopt;
    }
    ::utimes(path.c_str(), nullptr);  // recently used
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) files_[name].stamp = stampOf(st);
    return result;
  }

  void store(const ByteRequest& r, const Blob& blob) {
    const std::uint64_t bytes = blob ? blob->size() : 0;
    if (sizeof(Header) + bytes > maxBytes_) return;  // never kept
    Header h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.length = blob ? bytes : kAbsentLength;
    h.crc = blob ? crcOf(blob->data(), blob->size()) : 0;
    const std::string name = fileName(r);
    const fs::path path = dir_ / name;
    const fs::path tmp = dir_ / (name + "." + std::to_string(::getpid()) + "." +
                                 std::to_string(tmpCounter_++) + ".tmp");
    {
      std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
      f.write(reinterpret_cast<const char*>(&h), sizeof h);
      if (blob) f.write(reinterpret_cast<const char*>(blob->data()), std::streamsize(bytes));
      if (!f) {  // a full disk: the answer is still good, it is just not kept
        f.close();
        std::error_code ec;
        fs::remove(tmp, ec);
        return;
      }
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
      fs::remove(tmp, ec);
      return;
    }
    std::lock_guard lock(mutex_);
    forgetLocked(name);
    struct stat st {};
    const std::uint64_t stamp = ::stat(path.c_str(), &st) == 0 ? stampOf(st) : 0;
    files_[name] = {sizeof(Header) + bytes, stamp};
    total_ += sizeof(Header) + bytes;
    evictLocked();
  }

  void forgetLocked(const std::string& name) {
    auto it = files_.find(name);
    if (it == files_.end()) return;
    total_ -= it->second.bytes;
    files_.erase(it);
  }

  void evictLocked() {
    while (total_ > maxBytes_ && !files_.empty()) {
      auto oldest = std::min_element(files_.begin(), files_.end(), [](const auto& a, const auto& b) {
        return a.second.stamp < b.second.stamp;
      });
      std::error_code ec;
      fs::remove(dir_ / oldest->first, ec);
      total_ -= oldest->second.bytes;
      files_.erase(oldest);
    }
  }
};

}  // namespace

Result<std::unique_ptr<ByteStore>> openDiskCache(std::unique_ptr<ByteStore> inner,
                                                 const std::filesystem::path& dir,
                                                 std::uint64_t maxBytes) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec))
    return ioError(dir.string(), "cannot create the cache folder: " + ec.message());
  // Writable? (a read-only cache folder is the user's error, said once)
  const fs::path probe = dir / (".probe." + std::to_string(::getpid()));
  {
    std::ofstream f(probe);
    if (!f) return ioError(dir.string(), "the cache folder is not writable");
  }
  fs::remove(probe, ec);
  return std::unique_ptr<ByteStore>(new DiskCacheStore(std::move(inner), dir, maxBytes));
}

}  // namespace thinvol
