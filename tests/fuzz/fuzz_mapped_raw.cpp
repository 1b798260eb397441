// The NRRD / MetaImage header parser and the mapped source behind it: the
// input is a header (with attached data, or naming the detached data file
// that sits beside it), opened by openMappedRaw and read a chunk at each
// end. Byte 0 picks the name: .nrrd, .nhdr, .mha or .mhd.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "FuzzScratch.hpp"
#include "SourceFactories.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kNames[] = {"v.nrrd", "v.nhdr", "v.mha", "v.mhd"};
  const std::filesystem::path dir = thinvol::fuzz::freshScratch();
  const std::filesystem::path header = dir / kNames[data[0] % 4];
  thinvol::fuzz::writeFile(header,
                           std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  // Detached data for headers that name it (the seeds do): 4 KiB.
  const std::string raw(4096, '\x5a');
  thinvol::fuzz::writeFile(dir / "v.raw", raw);
  thinvol::fuzz::writeFile(dir / "data.raw", raw);
  (void)thinvol::source::looksLikeMappedRaw(header);
  auto src = thinvol::source::openMappedRaw(header, thinvol::fuzz::boundedOptions());
  if (src.ok()) thinvol::fuzz::readCorners(**src);
  return 0;
}
