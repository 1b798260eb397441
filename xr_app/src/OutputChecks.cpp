// Output paths checked before the work that fills them (a render of minutes
// must not end in "cannot write").
#include <algorithm>
#include <cctype>
#include <filesystem>

#include <unistd.h>

#include "Commands.hpp"
#include "scene/LayerExport.hpp"

namespace thinvol::app {

namespace fs = std::filesystem;

fs::path normalOut(const std::string& text) {
  fs::path p(text);
  while (p.has_relative_path() && p.filename().empty()) p = p.parent_path();
  return p;
}

fs::path sibling(const fs::path& out, const char* what) {
  fs::path p = out;
  p += std::string(what) + std::to_string(::getpid());
  return p;
}

Result<void> moveIntoPlace(const fs::path& tmp, const fs::path& out) {
  std::error_code ec;
  fs::path old;
  if (fs::symlink_status(out, ec).type() != fs::file_type::not_found) {
    old = sibling(out, ".old-");
    fs::remove_all(old, ec);
    fs::rename(out, old, ec);
    if (ec) return ioError(out.string(), "cannot replace: " + ec.message());
  }
  fs::rename(tmp, out, ec);
  if (ec) {
    std::error_code back;
    if (!old.empty()) fs::rename(old, out, back);
    return ioError(out.string(), "cannot rename the finished result into place: " + ec.message());
  }
  if (!old.empty()) fs::remove_all(old, ec);
  return {};
}

Result<void> publishExport(const fs::path& staging, const fs::path& out) {
  std::error_code ec;
  if (fs::symlink_status(out, ec).type() == fs::file_type::not_found) {
    fs::rename(staging, out, ec);
    if (ec) return ioError(out.string(), "cannot rename the finished export into place: " + ec.message());
    return {};
  }
  for (const auto& entry : fs::directory_iterator(staging, ec)) {
    const fs::path target = out / entry.path().filename();
    if (entry.is_directory()) {  // layers/: replace the numbered files only
      fs::create_directories(target, ec);
      if (ec) return ioError(target.string(), "cannot create the folder: " + ec.message());
      removeLayerFiles(target);
      for (const auto& file : fs::directory_iterator(entry.path(), ec)) {
        fs::rename(file.path(), target / file.path().filename(), ec);
        if (ec) return ioError((target / file.path().filename()).string(), "cannot move: " + ec.message());
      }
    } else {
      fs::rename(entry.path(), target, ec);
      if (ec) return ioError(target.string(), "cannot move: " + ec.message());
    }
  }
  fs::remove_all(staging, ec);
  return {};
}

Result<void> checkPngOutput(const std::string& path, const std::string& option) {
  const fs::path p(path);
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".png")
    return badInput(option, "'" + path + "': the image is written as PNG; name it .png");
  std::error_code ec;
  if (fs::is_directory(p, ec)) return badInput(path, "is a folder; give a file name");
  const fs::path parent = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  if (!fs::is_directory(parent, ec))
    return badInput(path, "the folder " + parent.string() + " does not exist");
  return {};
}

}  // namespace thinvol::app
