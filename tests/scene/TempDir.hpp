// A fresh folder per test for the reader tests: under the system temp folder,
// named after the suite's prefix, the test and the process (ctest -j runs
// several test processes at once), removed after the test.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <utility>

#include "scene/Volume.hpp"

namespace thinvol::test {

inline double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Voxels that differ from their neighbours, negative for int16 and fractional
// for float32 (geometry left at the defaults): for reader round trips.
inline Volume patternVolume(glm::ivec3 dims, VoxelType type) {
  Volume v(dims, type);
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        double x = double((i * 7 + j * 13 + k * 29) % 251);
        if (type == VoxelType::I16) x = x * 100 - 12000;
        if (type == VoxelType::U16) x = x * 250 + 3;
        if (type == VoxelType::F32) x = x * 0.25 - 20.125;
        v.setVoxel(i, j, k, x);
      }
  return v;
}

class TempDirTest : public ::testing::Test {
 protected:
  // keepOnFailure leaves the folder of a failed test for a look at its files.
  explicit TempDirTest(std::string prefix, bool keepOnFailure = false)
      : prefix_(std::move(prefix)), keepOnFailure_(keepOnFailure) {}

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + "-" + info->name() + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (keepOnFailure_ && HasFailure()) return;
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  std::filesystem::path path(const std::string& name) const { return dir_ / name; }

  std::filesystem::path writeFile(const std::string& name, const std::string& bytes) const {
    std::ofstream(path(name), std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    return path(name);
  }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
  bool keepOnFailure_;
};

}  // namespace thinvol::test
