// Volume files through ITK: NRRD (raw, gzip), NIfTI-1 (.nii, .nii.gz),
// MetaImage (.mha/.mhd), TIFF (a folder of 2-D slices or one multi-page file),
// DICOM series (a folder), and raw with explicit dimensions.
//
// Sizes declared by a header are checked before anything is allocated:
// against the bytes the file(s) can hold (uncompressed data must be present;
// compressed data cannot expand by more than kMaxCompressionRatio) and against
// the memory budget. A 93-byte header never makes us allocate 17 GB.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>

#include <glm/glm.hpp>

#include "scene/Result.hpp"
#include "scene/Volume.hpp"

namespace thinvol {

// zlib's deflate cannot expand data by more than about 1032:1.
inline constexpr double kMaxCompressionRatio = 1100.0;

struct RawVolumeSpec {
  glm::ivec3 dims{0};
  VoxelType type = VoxelType::U8;
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  bool bigEndian = false;
  std::uint64_t headerBytes = 0;  // bytes to skip at the start of the file
};

struct VolumeLoadOptions {
  std::optional<RawVolumeSpec> raw;  // set: read the file as raw voxels
  std::uint64_t maxMemoryBytes = 0;  // 0: defaultMemoryBudget()
};

// Half of the physical memory of this machine.
std::uint64_t defaultMemoryBudget();

// Parses a size such as "8G", "512M", "1.5GiB", "123456" (bytes). Returns
// nullopt for anything else.
std::optional<std::uint64_t> parseByteSize(std::string_view text);

Result<Volume> loadVolume(const std::filesystem::path& path, const VolumeLoadOptions& options = {});

// Writes a volume; the format follows the extension (.nrrd/.nhdr, .nii,
// .nii.gz, .mha/.mhd, .tif/.tiff as one multi-page file). NRRD and NIfTI are
// gzip-compressed when compress is true. Written atomically (temp + rename).
Result<void> saveVolume(const Volume& volume, const std::filesystem::path& path,
                        bool compress = true);

}  // namespace thinvol
