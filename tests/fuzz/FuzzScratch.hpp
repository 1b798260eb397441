// Shared by the fuzz targets that hand their input to a reader as files: a
// scratch folder per process (in /dev/shm when there is one, so a run does
// not wear a disk), emptied before each input, and a bounded read of a
// source's chunks.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "LibraryOutput.hpp"
#include "scene/Result.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol::fuzz {

inline const std::filesystem::path& scratchRoot() {
  static const std::filesystem::path root = [] {
    std::error_code ec;
    const std::filesystem::path shm = "/dev/shm";
    const std::filesystem::path base =
        std::filesystem::is_directory(shm, ec) ? shm : std::filesystem::temp_directory_path();
    return base / ("thinvol-fuzz-" + std::to_string(::getpid()));
  }();
  // libFuzzer ends a timed run with exit(): the folder goes then.
  static const bool cleanup = [] {
    return std::atexit([] {
             std::error_code ec;
             std::filesystem::remove_all(scratchRoot(), ec);
           }) == 0;
  }();
  (void)cleanup;
  return root;
}

// The user is owed one line (Error::message() makes it one) and nothing
// else: what a library prints while call() runs is a finding (abort()).
template <class F>
auto quietly(F&& call) {
  detail::LibraryOutput said;
  auto result = call();
  if (const std::string text = said.take(); !text.empty()) {
    std::fprintf(stderr, "a reader printed:\n%s\n", text.c_str());
    std::abort();
  }
  return result;
}

// An empty folder for this input.
inline std::filesystem::path freshScratch() {
  std::error_code ec;
  std::filesystem::remove_all(scratchRoot(), ec);
  std::filesystem::create_directories(scratchRoot());
  return scratchRoot();
}

// A file the input's own layout makes impossible (a key "0/c/1" and then
// "0/c/1/2": no folder can hold both) is left out, as no store has it.
inline void writeFile(const std::filesystem::path& p, std::string_view bytes) {
  std::error_code ec;
  std::filesystem::create_directories(p.parent_path(), ec);
  if (ec) return;
  std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

// Options that keep one input's work small: a hostile header may declare
// any size, the reader must refuse it, not allocate it.
inline SourceOptions boundedOptions() {
  SourceOptions o;
  o.maxChunkBytes = std::uint64_t(4) << 20;
  o.maxMemoryBytes = std::uint64_t(64) << 20;
  return o;
}

// Reads the first and the last chunk of every level (each at most
// boundedOptions().maxChunkBytes), and asks their presence.
inline void readCorners(VolumeSource& src) {
  for (int l = 0; l < src.levelCount(); ++l) {
    const SourceLevel& level = src.level(l);
    if (level.chunkVoxels() * bytesPerVoxel(src.type()) > (std::uint64_t(16) << 20)) continue;
    const glm::ivec3 chunks[] = {glm::ivec3(0), level.chunkCount() - 1};
    for (const glm::ivec3& c : chunks) (void)src.presence(l, c);
    auto r = src.readChunks(l, chunks);
    (void)r;
  }
}

}  // namespace thinvol::fuzz
