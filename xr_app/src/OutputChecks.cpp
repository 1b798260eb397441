// Output paths checked before the work that fills them (a render of minutes
// must not end in "cannot write").
#include <algorithm>
#include <cctype>
#include <filesystem>

#include "Commands.hpp"

namespace thinvol::app {

Result<void> checkPngOutput(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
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
