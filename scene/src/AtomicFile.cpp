#include "scene/AtomicFile.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

namespace thinvol {

namespace {

bool fsyncPath(const std::filesystem::path& p, bool directory) {
  int fd = ::open(p.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return false;
  bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

std::filesystem::path tempPathFor(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  // Keep the whole extension (".nii.gz" too) last: writers such as ITK pick
  // the format from it.
  std::string file = path.filename().string();
  std::size_t dot = file.find('.', 1);
  std::string stem = dot == std::string::npos ? file : file.substr(0, dot);
  std::string ext = dot == std::string::npos ? std::string() : file.substr(dot);
  std::string tag = ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  return path.parent_path() / ("." + stem + tag + ext);
}

}  // namespace

Result<void> writeFileAtomically(
    const std::filesystem::path& path,
    const std::function<Result<void>(const std::filesystem::path&)>& write) {
  std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    return ioError(path.string(), "folder does not exist: " + dir.string());
  std::filesystem::path tmp = tempPathFor(path);
  Result<void> r = write(tmp);
  if (!r.ok()) {
    std::filesystem::remove(tmp, ec);
    return r;
  }
  if (!fsyncPath(tmp, false)) {
    std::filesystem::remove(tmp, ec);
    return ioError(path.string(), std::string("cannot sync: ") + std::strerror(errno));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    int e = errno;
    std::filesystem::remove(tmp, ec);
    return ioError(path.string(), std::string("cannot rename into place: ") + std::strerror(e));
  }
  fsyncPath(dir, true);
  return {};
}

Result<void> writeBytesAtomically(const std::filesystem::path& path, const void* data,
                                  std::size_t size) {
  return writeFileAtomically(path, [&](const std::filesystem::path& tmp) -> Result<void> {
    int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0)
      return ioError(path.string(), std::string("cannot create: ") + std::strerror(errno));
    const char* p = static_cast<const char*>(data);
    std::size_t left = size;
    while (left > 0) {
      ssize_t n = ::write(fd, p, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        int e = errno;
        ::close(fd);
        return ioError(path.string(), std::string("cannot write: ") + std::strerror(e));
      }
      p += n;
      left -= std::size_t(n);
    }
    if (::close(fd) != 0)
      return ioError(path.string(), std::string("cannot close: ") + std::strerror(errno));
    return {};
  });
}

}  // namespace thinvol
