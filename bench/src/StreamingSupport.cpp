// The streaming part's instruments.
#include "StreamingSupport.hpp"

#include <fstream>
#include <string>

namespace thinvol::bench {

namespace {
bool gPeakReset = false;
}

CountingSource::CountingSource(VolumeSource& inner) : inner_(inner) {
  name_ = inner.name();
  format_ = inner.format();
  type_ = inner.type();
  fill_ = inner.fillValue();
  for (int l = 0; l < inner.levelCount(); ++l) levels_.push_back(inner.level(l));
}

std::vector<Result<ChunkData>> CountingSource::readChunks(int level,
                                                          std::span<const glm::ivec3> chunks) {
  auto out = inner_.readChunks(level, chunks);
  std::uint64_t present = 0, bytes = 0;
  for (const auto& r : out)
    if (r.ok() && r.value()) {
      ++present;
      bytes += r.value()->size();
    }
  chunks_ += chunks.size();
  present_ += present;
  bytes_ += bytes;
  return out;
}

ProcessMemory processMemory() {
  ProcessMemory m;
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) m.rssBytes = std::stoull(line.substr(6)) * 1024;
    if (line.rfind("VmHWM:", 0) == 0) m.peakBytes = std::stoull(line.substr(6)) * 1024;
  }
  m.peakWasReset = gPeakReset;
  return m;
}

void resetPeakRss() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  gPeakReset = bool(out);
}

std::uint64_t directoryBytes(const std::filesystem::path& dir) {
  std::uint64_t total = 0;
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec))
    if (it->is_regular_file(ec)) total += it->file_size(ec);
  return total;
}

}  // namespace thinvol::bench
