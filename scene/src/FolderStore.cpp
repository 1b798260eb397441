// The objects of a local folder: a key is a path relative to the root.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "scene/ByteStore.hpp"

namespace thinvol {
namespace {

// Keys come from metadata: never let one climb out of the store.
bool leavesStore(std::string_view key) {
  if (!key.empty() && key.front() == '/') return true;
  std::size_t start = 0;
  while (start <= key.size()) {
    const std::size_t end = std::min(key.find('/', start), key.size());
    if (key.substr(start, end - start) == "..") return true;
    start = end + 1;
  }
  return false;
}

class FolderStore final : public ByteStore {
 public:
  explicit FolderStore(std::filesystem::path root) : root_(std::move(root)) {}

  std::vector<Result<Blob>> fetch(std::span<const ByteRequest> requests) override {
    std::vector<Result<Blob>> out;
    out.reserve(requests.size());
    for (const ByteRequest& r : requests) out.push_back(fetchFile(r));
    return out;
  }

  std::string describe(std::string_view key) const override {
    return key.empty() ? root_.string() : (root_ / std::string(key)).string();
  }

 private:
  std::filesystem::path root_;

  Result<Blob> fetchFile(const ByteRequest& r) const {
    const std::string where = describe(r.key);
    // Keys come from metadata: never let one climb out of the store.
    if (leavesStore(r.key)) return badInput(where, "key leaves the store");
    const int fd = ::open(where.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      if (errno == ENOENT || errno == ENOTDIR) return Blob{};
      return ioError(where, std::string("cannot open: ") + std::strerror(errno));
    }
    struct Closer {
      int fd;
      ~Closer() { ::close(fd); }
    } closer{fd};
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) return ioError(where, "not a regular file");
    const std::uint64_t size = std::uint64_t(st.st_size);
    std::uint64_t offset = r.offset, length = r.length;
    if (r.suffix) {
      if (length > size)
        return badInput(where,
                        "file is shorter than the " + std::to_string(length) + " bytes asked for");
      offset = size - length;
    } else if (length == ByteRequest::kWhole) {
      if (offset > size) return badInput(where, "offset past the end of the file");
      length = size - offset;
    } else if (offset > size || length > size - offset) {
      return badInput(where, "range " + std::to_string(offset) + "+" + std::to_string(length) +
                                 " past the end of the file (" + std::to_string(size) + " bytes)");
    }
    if (length > r.maxBytes)
      return badInput(where, "object of " + std::to_string(length) +
                                 " bytes is larger than the limit of " +
                                 std::to_string(r.maxBytes));
    std::vector<std::byte> bytes(length);
    std::uint64_t done = 0;
    while (done < length) {
      const ssize_t n = ::pread(fd, bytes.data() + done, length - done, off_t(offset + done));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        return ioError(where, n < 0 ? std::string("read failed: ") + std::strerror(errno)
                                    : std::string("file shrank while reading"));
      done += std::uint64_t(n);
    }
    return Blob(std::move(bytes));
  }
};

}  // namespace

std::unique_ptr<ByteStore> openFolderStore(const std::filesystem::path& root) {
  return std::make_unique<FolderStore>(root);
}

}  // namespace thinvol
