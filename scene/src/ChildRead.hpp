// Reads a volume in a forked child process, for the libraries that cannot
// be made safe in-process: GDCM (behind ITK's DICOM reader) asserts,
// aborts, allocates what a damaged header claims and can loop on a hostile
// file, and no check of ours before it could cover a format that large.
// The child runs `read`, bounded in memory (RLIMIT_AS: what the parent has
// mapped plus `memoryBytes` plus 1 GiB; not in the sanitizer builds)
// and in time (killed past `seconds`), with its standard streams silenced,
// and sends the volume or the error back through a memfd. The parent turns
// a crash, a kill or a memory failure into one error line for `where`.
// Peak memory: the child's volume, then the memfd's copy and the parent's
// (twice the volume for the moment of the hand-over). Private to scene.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "scene/Result.hpp"
#include "scene/Volume.hpp"

namespace thinvol::detail {

// The wall-clock bound of a child read: 10 s plus 1 s per 32 MiB of input
// (GDCM's series scan took 19 s over two hostile 2 KB files).
double childReadSeconds(std::uint64_t inputBytes);

// memoryBytes: the volume budget plus what the library may hold of the
// input besides (its size).
Result<Volume> readInChild(const std::string& where, const char* library,
                           std::uint64_t memoryBytes, double seconds,
                           const std::function<Result<Volume>()>& read);

}  // namespace thinvol::detail
