// The VolumeSource implementations behind openVolumeSource, one per file.
// Private to scene. Each `looksLike*` is a cheap test on the name and at most
// a few header bytes; each `open*` checks everything it reads and returns
// one-line errors (where = the path or URL).
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "scene/Result.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol::source {

// OME-Zarr (NGFF 0.4 on Zarr v2, NGFF 0.5 on Zarr v3) or a bare Zarr array,
// in a folder or under an http(s) URL (ZarrSource.cpp).
bool looksLikeZarr(const std::string& pathOrUrl);
Result<std::unique_ptr<VolumeSource>> openZarr(const std::string& pathOrUrl,
                                               const SourceOptions& options);

// A folder of numbered 2-D TIFF slices or one multi-page TIFF, read lazily
// with libtiff: only the strips/tiles a chunk needs (TiffStackSource.cpp).
bool looksLikeTiffStack(const std::filesystem::path& path);
Result<std::unique_ptr<VolumeSource>> openTiffStack(const std::filesystem::path& path,
                                                    const SourceOptions& options);

// Uncompressed NRRD (attached or detached data), MetaImage (.mha/.mhd with
// raw data) memory-mapped (MappedRawSource.cpp).
bool looksLikeMappedRaw(const std::filesystem::path& path);
Result<std::unique_ptr<VolumeSource>> openMappedRaw(const std::filesystem::path& path,
                                                    const SourceOptions& options);

}  // namespace thinvol::source
