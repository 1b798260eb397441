// A session folder through loadSession (after its hash check, field by
// field: session.json's schema and ranges, ray_lengths.csv, curved.ply
// through the PLY guard and OpenMesh), and a strokes file through
// parseStrokes. Byte 0 < 0x80: the input is a strokes file. Else the rest is
// session.json, then ray_lengths.csv, then curved.ply, split at the first
// two NUL bytes; the files' sizes and hashes in session.json are taken as
// they are (the seeds' match their files, so mutations of the text reach
// the parsers, mutations of the data files the hash check first).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "FuzzScratch.hpp"
#include "interaction/Session.hpp"
#include "interaction/Strokes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string_view in(reinterpret_cast<const char*>(data + 1), size - 1);
  if (data[0] < 0x80) {
    (void)thinvol::interaction::parseStrokes(std::string(in), "strokes.json");
    return 0;
  }
  const std::filesystem::path dir = thinvol::fuzz::freshScratch() / "session";
  const std::size_t a = in.find('\0');
  const std::size_t b = a == std::string_view::npos ? a : in.find('\0', a + 1);
  thinvol::fuzz::writeFile(dir / "session.json", in.substr(0, a));
  if (a != std::string_view::npos)
    thinvol::fuzz::writeFile(dir / "ray_lengths.csv",
                             in.substr(a + 1, b == std::string_view::npos ? b : b - a - 1));
  if (b != std::string_view::npos) thinvol::fuzz::writeFile(dir / "curved.ply", in.substr(b + 1));
  (void)thinvol::interaction::loadSession(dir);
  return 0;
}
