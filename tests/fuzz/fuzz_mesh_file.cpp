// Mesh files through readMesh: our PLY header guard and OBJ vertex scan,
// then OpenMesh's readers and our checks of what they deliver. Byte 0 picks
// the name (.obj, .ply, .off, .stl) and whether UVs are asked for; the rest
// is the file. Nothing may be printed (FuzzScratch.hpp quietly).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "FuzzScratch.hpp"
#include "scene/Mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kNames[] = {"m.obj", "m.ply", "m.off", "m.stl"};
  const std::filesystem::path file = thinvol::fuzz::freshScratch() / kNames[data[0] % 4];
  thinvol::fuzz::writeFile(file, std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  (void)thinvol::fuzz::quietly([&] { return thinvol::readMesh(file, (data[0] & 4) != 0); });
  return 0;
}
