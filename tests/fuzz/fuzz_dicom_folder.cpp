// DICOM through loadVolume: GDCM (behind ITK's GDCMImageIO and
// GDCMSeriesFileNames) reads one .dcm file or orders a folder's series.
// Byte 0 even: a folder of two slices, the rest being a little-endian
// 16-bit length n, n bytes of the first file and the second file; odd: one
// file v.dcm. A 64 MiB budget: a header may declare any size, the reader
// must refuse it, not allocate it. The reads run in a child process
// (ChildRead.hpp), bounded here to 5 s so that libFuzzer's 10 s timeout
// sees our bound work; nothing may be printed (FuzzScratch.hpp quietly).
// Seeds: write_dicom_seeds.
#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <string_view>

#include "FuzzScratch.hpp"
#include "scene/VolumeIO.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::filesystem::path dir = thinvol::fuzz::freshScratch();
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  std::filesystem::path target;
  if (data[0] & 1) {
    target = dir / "v.dcm";
    thinvol::fuzz::writeFile(target, bytes);
  } else {
    if (bytes.size() < 2) return 0;
    const std::size_t n = std::min<std::size_t>(
        std::size_t(std::uint8_t(bytes[0])) | std::size_t(std::uint8_t(bytes[1])) << 8,
        bytes.size() - 2);
    target = dir / "series";
    thinvol::fuzz::writeFile(target / "slice_0000.dcm", bytes.substr(2, n));
    thinvol::fuzz::writeFile(target / "slice_0001.dcm", bytes.substr(2 + n));
  }
  thinvol::VolumeLoadOptions o;
  o.maxMemoryBytes = std::uint64_t(64) << 20;
  o.readerSeconds = 5;
  (void)thinvol::fuzz::quietly([&] { return thinvol::loadVolume(target, o); });
  return 0;
}
