// Volume files through ITK: NRRD (raw, gzip), NIfTI-1 (.nii, .nii.gz),
// MetaImage (.mha/.mhd), TIFF (a folder of 2-D slices or one multi-page file),
// DICOM series (a folder), and raw with explicit dimensions; OME-Zarr / Zarr
// stores are read one level whole here (VolumeSource reads them lazily).
//
// Sizes declared by a header are checked before anything is allocated:
// against the bytes the file(s) can hold (uncompressed data must be present;
// compressed data cannot expand by more than kMaxCompressionRatio) and against
// the memory budget. A 93-byte header never makes us allocate 17 GB.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string_view>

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
  int level = 0;  // multiscale stores (OME-Zarr): the level read, 0 = finest
  // http(s) stores: SourceOptions::cacheDir / cacheDirBytes.
  std::string cacheDir;
  std::uint64_t cacheDirBytes = std::uint64_t(10) << 30;
  // DICOM (and files of unknown extension) are read in a child process,
  // killed past this many seconds; 0: 10 s plus 1 s per 32 MiB of input.
  double readerSeconds = 0;
};

// Half of the physical memory of this machine.
std::uint64_t defaultMemoryBudget();

// Parses a size such as "8G", "512M", "1.5GiB", "2k", "123456" (bytes).
// Units k, m, g, t, p, e (optionally followed by b or ib, any case) are
// binary multiples (1024). Returns nullopt for anything else, including
// negative sizes, fractional bytes and sizes beyond 2^64 - 1.
std::optional<std::uint64_t> parseByteSize(std::string_view text);

// Reads a volume file or folder. Every failure is an Error whose where is the
// path and whose what is one lower-case line; nothing throws. The loaded
// volume has its statistics (value range, bricks) computed.
Result<Volume> loadVolume(const std::filesystem::path& path, const VolumeLoadOptions& options = {});

// Writes a volume; the format follows the extension: .nrrd, .nii, .nii.gz,
// .mha, .tif/.tiff (one multi-page file; TIFF keeps no origin or direction).
// With compress, NRRD is gzip-encoded, MetaImage zlib-compressed and TIFF
// deflate-compressed; NIfTI follows its name (.nii.gz compressed, .nii not).
// Written atomically (temp + rename), so the detached-header variants
// (.nhdr, .mhd: two files) are refused.
Result<void> saveVolume(const Volume& volume, const std::filesystem::path& path,
                        bool compress = true);

enum class SliceFormat { Tiff, Dicom };

// Writes one 2-D file per z slice into folder (created if missing):
// slice_0000.tif, ... or slice_0000.dcm, ... (one DICOM CT series with image
// position, orientation and spacing per slice; integer voxel types only).
// loadVolume(folder) reads either back. Each file is written atomically; the
// folder as a whole is not.
Result<void> saveVolumeSlices(const Volume& volume, const std::filesystem::path& folder,
                              SliceFormat format);

}  // namespace thinvol
