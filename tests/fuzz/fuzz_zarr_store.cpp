// A whole Zarr store through openZarr: metadata, chunk keys, codecs, fill
// values and the shard index of sharded v3 arrays. The input is the store's
// files, each introduced by a line "--- <key>" and running to the next such
// line (or the end); they are written to a scratch folder (tmpfs), the store
// opened with bounded options and a chunk read at each end of every level.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "FuzzScratch.hpp"
#include "SourceFactories.hpp"

namespace {

constexpr std::string_view kMark = "--- ";
constexpr int kMaxFiles = 64;

// Keys as a store has them; anything else (absolute, "..", odd bytes) is
// dropped, so no input writes outside the scratch folder.
bool safeKey(std::string_view key) {
  if (key.empty() || key.size() > 80 || key.front() == '/' || key.back() == '/') return false;
  int depth = 0;
  for (std::size_t i = 0; i < key.size(); ++i) {
    const char c = key[i];
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-' || c == '/';
    if (!ok) return false;
    if (c == '/' && ++depth > 8) return false;
  }
  return key.find("..") == std::string_view::npos && key.find("//") == std::string_view::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  const std::filesystem::path dir = thinvol::fuzz::freshScratch() / "store";
  std::filesystem::create_directories(dir);
  std::size_t at = in.starts_with(kMark) ? 0 : in.find(std::string("\n") + std::string(kMark));
  for (int files = 0; at != std::string_view::npos && files < kMaxFiles; ++files) {
    if (in[at] == '\n') ++at;
    const std::size_t keyStart = at + kMark.size();
    const std::size_t keyEnd = in.find('\n', keyStart);
    if (keyEnd == std::string_view::npos) break;
    const std::size_t next = in.find(std::string("\n") + std::string(kMark), keyEnd);
    const std::string_view key = in.substr(keyStart, keyEnd - keyStart);
    const std::string_view body =
        in.substr(keyEnd + 1, (next == std::string_view::npos ? in.size() : next) - keyEnd - 1);
    if (safeKey(key)) thinvol::fuzz::writeFile(dir / std::string(key), body);
    at = next;
  }
  auto src = thinvol::source::openZarr(dir.string(), thinvol::fuzz::boundedOptions());
  if (src.ok()) thinvol::fuzz::readCorners(**src);
  return 0;
}
