// The TIFF stack opener (libtiff behind TiffStackSource): byte 0 picks a
// single (multi-page) file or a folder of two slices (the input twice, the
// second one cut short when byte 0 says so); the source is opened and a
// chunk read at each end of every level.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "FuzzScratch.hpp"
#include "SourceFactories.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::filesystem::path dir = thinvol::fuzz::freshScratch();
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  std::filesystem::path target;
  if (data[0] & 1) {  // a folder of slices
    target = dir / "slices";
    thinvol::fuzz::writeFile(target / "s1.tif", bytes);
    thinvol::fuzz::writeFile(target / "s2.tif",
                             data[0] & 2 ? bytes.substr(0, bytes.size() / 2) : bytes);
  } else {
    target = dir / "stack.tif";
    thinvol::fuzz::writeFile(target, bytes);
  }
  (void)thinvol::source::looksLikeTiffStack(target);
  auto src = thinvol::source::openTiffStack(target, thinvol::fuzz::boundedOptions());
  if (src.ok()) thinvol::fuzz::readCorners(**src);
  return 0;
}
