// Single-file volumes through loadVolume: our header guards (NIfTI,
// MetaImage), the size checks, then ITK's readers (niftilib, MetaIO,
// NrrdIO). Byte 0 picks the name (.nii, .hdr with a 4 KiB .img beside it,
// .mha, .mhd with v.raw, .nrrd, .nhdr with v.raw); the rest is the file.
// A 64 MiB budget: a header may declare any size, the reader must refuse
// it, not allocate it; and nothing may be printed (FuzzScratch.hpp quietly).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "FuzzScratch.hpp"
#include "scene/VolumeIO.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kNames[] = {"v.nii", "v.hdr", "v.mha", "v.mhd", "v.nrrd", "v.nhdr"};
  const std::filesystem::path dir = thinvol::fuzz::freshScratch();
  const std::filesystem::path file = dir / kNames[data[0] % 6];
  thinvol::fuzz::writeFile(file, std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  const std::string raw(4096, '\x5a');
  thinvol::fuzz::writeFile(dir / "v.img", raw);
  thinvol::fuzz::writeFile(dir / "v.raw", raw);
  thinvol::VolumeLoadOptions o;
  o.maxMemoryBytes = std::uint64_t(64) << 20;
  (void)thinvol::fuzz::quietly([&] { return thinvol::loadVolume(file, o); });
  return 0;
}
