// Atomic file replacement: write to a temporary file beside the target, fsync,
// rename over the target, fsync the folder. A crash leaves either the old or
// the new file, never half of one.
#pragma once

#include <filesystem>
#include <functional>

#include "scene/Result.hpp"

namespace thinvol {

// Calls write(tempPath) and, if it succeeds, moves tempPath over path.
// The temporary file is removed on failure.
Result<void> writeFileAtomically(
    const std::filesystem::path& path,
    const std::function<Result<void>(const std::filesystem::path&)>& write);

// Writes bytes atomically.
Result<void> writeBytesAtomically(const std::filesystem::path& path, const void* data,
                                  std::size_t size);

}  // namespace thinvol
