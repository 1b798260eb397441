// The headers of MappedRawSource: uncompressed NRRD (attached or detached
// data) and MetaImage (.mha with LOCAL data, .mhd naming one raw file),
// parsed here, not by ITK, because ITK reads these formats whole. The parser
// is small and bounded: at most `limit` bytes of header text, only the fields
// that say where the voxels are and how they are placed, every size checked
// for overflow. The placement is what loadVolume (ITK's NRRD and MetaImage
// readers) gives: NRRD space directions split into spacing (their lengths)
// and unit axes, RAS/LAS coordinates turned into LPS; MetaImage axes are
// TransformMatrix rows. Private to scene.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "scene/Result.hpp"
#include "scene/Volume.hpp"

namespace thinvol::source {

constexpr std::size_t kMaxHeaderBytes = 1u << 20;

// Where the voxels are and how they sit in space, as a header declares them.
struct RawLayout {
  std::filesystem::path data;  // the file holding the voxels
  std::uint64_t offset = 0;    // bytes before them (for attached data, the header)
  std::int64_t byteSkip = 0;   // further bytes to skip; -1: the data ends the file
  std::uint64_t lineSkip = 0;  // NRRD: lines to skip first
  std::size_t dim = 3;         // 2: one slice
  std::array<std::uint64_t, 3> dims{1, 1, 1};
  VoxelType type = VoxelType::U8;
  bool bigEndian = false;
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  glm::dmat3 direction{1.0};
};

std::string lower(std::string_view s);
// Lower-case names: .nrrd / .nhdr and .mha / .mhd.
bool isNrrdName(const std::string& lowerName);
bool isMetaName(const std::string& lowerName);

// The layout the header of path declares, from its first `limit` bytes (a
// header that does not end within them is an error); the format by the
// file's name (.nrrd/.nhdr: NRRD, else MetaImage). Sizes are checked for
// overflow, not yet against the data file.
Result<RawLayout> parseHeader(const std::filesystem::path& path, std::size_t limit);

}  // namespace thinvol::source
