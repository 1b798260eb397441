// Peak memory follows the volume budget: a 64 MiB volume that compresses to
// ~64 KiB (a size bomb within the compression-ratio rule) in each format
// ITK reads whole — NRRD (gzip), NIfTI (.nii.gz), MetaImage (zlib) — is
// refused under `--max-memory 16M` before anything is allocated, and read
// under 1G within the volume plus the reader's one staging copy plus a
// constant; a TIFF over the budget is read lazily instead (`check` reads
// none of its voxels), also far below the volume. The peak is GNU time's
// %M of the command (scripts/setup.sh installs `time`). In the sanitizer
// build (scripts/sanitize.sh) the peak holds ASan's shadow memory and
// quarantine, so there the results are checked and the peaks only printed.
#include <fstream>

#include "CliTestUtil.hpp"
#include "scene/ReaderCrash.hpp"
#include "scene/Volume.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol::test {

namespace {

class ResourceBounds : public CliFixture {
 protected:
  // The command under /usr/bin/time: its result and its peak RSS in bytes.
  RunResult runMeasured(const std::vector<std::string>& args, std::uint64_t& peak) {
    const fs::path out = dir / "rss.txt";
    RunResult r = runWith({"/usr/bin/time", "-f", "%M", "-o", out.string()}, args);
    // "Command exited with non-zero status N" comes first when it failed.
    std::ifstream in(out);
    std::uint64_t kib = 0;
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line.find_first_not_of("0123456789") == std::string::npos)
        kib = std::stoull(line);
    peak = kib * 1024;
    return r;
  }
};

TEST_F(ResourceBounds, PeakMemoryFollowsTheVolumeBudget) {
  const glm::ivec3 dims(256, 256, 1024);
  const std::uint64_t bytes = std::uint64_t(dims.x) * dims.y * dims.z;
  std::vector<fs::path> files;
  {
    Volume v(dims, VoxelType::U8);
    // Mostly air with a few bright slabs: compresses about 1000:1.
    auto* p = reinterpret_cast<std::uint8_t*>(v.bytes().data());
    for (int z = 0; z < dims.z; z += 64) std::fill_n(p + std::size_t(z) * dims.x * dims.y, 4096, 200);
    v.updateStatistics();
    for (const char* name : {"bomb.nrrd", "bomb.nii.gz", "bomb.mha", "bomb.tif"}) {
      files.push_back(dir / name);
      ASSERT_TRUE(saveVolume(v, files.back(), true).ok()) << name;
      ASSERT_LT(fs::file_size(files.back()), bytes / 100) << name;
    }
  }
  write("c.obj", "v 1 1 1\nv 100 1 1\nv 1 100 1\nf 1 2 3\n");
  auto check = [&](const fs::path& volume, const char* budget, std::uint64_t& peak) {
    return runMeasured({"check", "--max-memory", budget, "--volume", volume.string(), "--curved",
                        (dir / "c.obj").string(), "--flat", (dir / "c.obj").string()},
                       peak);
  };
  const double mib = 1048576.0;
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.filename().string());
    const bool lazy = f.extension() == ".tif";
    std::uint64_t small = 0, whole = 0;
    const RunResult refused = check(f, "16M", small);
    if (lazy) {
      EXPECT_NE(refused.out.find("(read lazily)"), std::string::npos) << refused.out;
    } else {
      expectOneErrorLine(refused, f.filename().string(), "--max-memory");
    }
    const RunResult r = check(f, "1G", whole);
    EXPECT_NE(r.out.find("dimensions   256 x 256 x 1024"), std::string::npos) << r.out << r.err;
    EXPECT_GT(small, 0u);
    EXPECT_GT(whole, bytes);
    if (!sanitizedBuild()) {
      // The budget plus a constant (the process itself: ~35 MiB here).
      const std::uint64_t constant = std::uint64_t(48) << 20;
      EXPECT_LT(small, (std::uint64_t(16) << 20) + constant) << "more than the 16M budget";
      // The volume, one staging copy (niftilib reads into its own buffer,
      // converting readers stage), and the constant.
      EXPECT_LT(whole, 2 * bytes + constant);
    }
    std::printf("[ bounds ] %s (%.0f MiB of voxels): peak RSS %.1f MiB under 16M, %.1f MiB "
                "under 1G\n",
                f.filename().string().c_str(), double(bytes) / mib, double(small) / mib,
                double(whole) / mib);
  }
}

// DICOM is read in a child process (ChildRead): refused under a small
// budget before anything is allocated, read under a large one with the
// peak of parent and child at most the volume twice plus the constant.
TEST_F(ResourceBounds, DicomReadInTheChildFollowsTheBudget) {
  const glm::ivec3 dims(256, 256, 96);
  const std::uint64_t bytes = std::uint64_t(dims.x) * dims.y * dims.z * 2;
  Volume v(dims, VoxelType::U16);
  v.updateStatistics();
  ASSERT_TRUE(saveVolumeSlices(v, dir / "series", SliceFormat::Dicom).ok());
  write("c.obj", "v 1 1 1\nv 100 1 1\nv 1 100 1\nf 1 2 3\n");
  auto check = [&](const char* budget, std::uint64_t& peak) {
    return runMeasured({"check", "--max-memory", budget, "--volume", (dir / "series").string(),
                        "--curved", (dir / "c.obj").string(), "--flat", (dir / "c.obj").string()},
                       peak);
  };
  std::uint64_t small = 0, whole = 0;
  expectOneErrorLine(check("4M", small), "series", "--max-memory");
  const RunResult r = check("1G", whole);
  EXPECT_NE(r.out.find("dimensions   256 x 256 x 96 (uint16)"), std::string::npos) << r.out << r.err;
  EXPECT_GT(small, 0u);
  if (!sanitizedBuild()) {
    const std::uint64_t constant = std::uint64_t(48) << 20;
    EXPECT_LT(small, (std::uint64_t(4) << 20) + constant);
    EXPECT_LT(whole, 2 * bytes + constant);
  }
  std::printf("[ bounds ] DICOM series (%.0f MiB of voxels): peak RSS %.1f MiB under 4M, %.1f "
              "MiB under 1G\n",
              double(bytes) / 1048576.0, double(small) / 1048576.0, double(whole) / 1048576.0);
}

}  // namespace

}  // namespace thinvol::test
