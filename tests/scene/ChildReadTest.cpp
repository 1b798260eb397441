// Reads in a bounded child process (scene/src/ChildRead.*): the volume and
// its geometry come back whole, an error comes back as it was, and a crash,
// a hang or a memory blow-up of the reader becomes one error line in the
// parent, which goes on. Then the DICOM readers through loadVolume: a file
// GDCM asserts on (found by fuzz_dicom_folder) is one error, a valid series
// still loads.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <iterator>
#include <new>
#include <thread>
#include <vector>

#include "../../scene/src/ChildRead.hpp"
#include "TempDir.hpp"
#include "scene/ReaderCrash.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol {
namespace {

using detail::readInChild;
constexpr std::uint64_t kBudget = std::uint64_t(256) << 20;

TEST(ChildRead, TheVolumeAndItsGeometryComeBackWhole) {
  Volume sent = test::patternVolume(glm::ivec3(17, 9, 5), VoxelType::I16);
  sent.setSpacing(glm::dvec3(0.5, 0.75, 2.25));
  sent.setOrigin(glm::dvec3(-3, 4, 100));
  const glm::dmat3 turn(0, 1, 0, -1, 0, 0, 0, 0, 1);
  sent.setDirection(turn);
  sent.updateStatistics();
  auto got = readInChild("v", "test", kBudget, 30, [&]() -> Result<Volume> {
    Volume v = sent;
    return v;
  });
  ASSERT_TRUE(got.ok()) << got.error().message();
  EXPECT_EQ(got->dims(), sent.dims());
  EXPECT_EQ(got->type(), sent.type());
  EXPECT_EQ(got->spacing(), sent.spacing());
  EXPECT_EQ(got->origin(), sent.origin());
  EXPECT_EQ(got->direction(), turn);
  ASSERT_EQ(got->byteSize(), sent.byteSize());
  EXPECT_TRUE(std::equal(got->bytes().begin(), got->bytes().end(), sent.bytes().begin()));
  EXPECT_EQ(got->valueRange(), sent.valueRange());
}

TEST(ChildRead, AnErrorComesBackAsItWas) {
  auto got = readInChild("x.dcm", "test", kBudget, 30, []() -> Result<Volume> {
    return Error{ErrorCode::Unsupported, "x.dcm", "slice 'a' holds 3 frames"};
  });
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.error().code, ErrorCode::Unsupported);
  EXPECT_EQ(got.error().message(), "x.dcm: slice 'a' holds 3 frames");
}

TEST(ChildRead, ACrashIsOneErrorLineAndTheParentGoesOn) {
  auto got = readInChild("bad.dcm", "DICOM", kBudget, 30, []() -> Result<Volume> {
    std::raise(SIGSEGV);
    return Volume();
  });
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.error().code, ErrorCode::BadInput);
  EXPECT_EQ(got.error().message(),
            "bad.dcm: the DICOM reader crashed on this file (SIGSEGV, an invalid memory "
            "access): it is damaged or not what its name says");
}

TEST(ChildRead, AHangIsKilledAtTheTimeBound) {
  const auto t0 = std::chrono::steady_clock::now();
  auto got = readInChild("loop.dcm", "DICOM", kBudget, 0.5, []() -> Result<Volume> {
    for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
  });
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.error().what.find("the DICOM reader did not finish within 0 s"),
            std::string::npos)
      << got.error().what;
  EXPECT_LT(test::secondsSince(t0), 5.0);
}

TEST(ChildRead, AnAllocationPastTheMemoryBoundIsAnError) {
  if (sanitizedBuild()) GTEST_SKIP() << "no address-space limit in sanitizer builds";
  auto got = readInChild("big.dcm", "DICOM", kBudget, 30, []() -> Result<Volume> {
    std::vector<char> claimed(std::size_t(64) << 30);  // what a damaged header claims
    claimed[claimed.size() - 1] = 1;
    return Volume();
  });
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.error().message(),
            "big.dcm: the reader ran out of its memory bound (the header claims more than the "
            "file holds)");
}

class ChildDicomTest : public test::TempDirTest {
 protected:
  ChildDicomTest() : TempDirTest("thinvol-child-dicom") {}
};

TEST_F(ChildDicomTest, AFileGdcmAssertsOnIsOneErrorAndASeriesStillLoads) {
  std::ifstream in(std::string(THINVOL_FUZZ_CORPUS_DIR) + "/fuzz_dicom_folder/gdcm_assert",
                   std::ios::binary);
  const std::string input{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_GT(input.size(), 1u);
  // The target's framing: byte 0 odd, one file.
  const auto file = writeFile("v.dcm", input.substr(1));
  auto bad = loadVolume(file);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message(),
            file.string() + ": the DICOM reader crashed on this file (SIGABRT, an abort or a "
                            "failed assertion): it is damaged or not what its name says");

  const Volume v = test::patternVolume(glm::ivec3(8, 6, 3), VoxelType::U16);
  ASSERT_TRUE(saveVolumeSlices(v, path("series"), SliceFormat::Dicom).ok());
  auto series = loadVolume(path("series"));
  ASSERT_TRUE(series.ok()) << series.error().message();
  EXPECT_EQ(series->dims(), v.dims());
  EXPECT_TRUE(std::equal(series->bytes().begin(), series->bytes().end(), v.bytes().begin()));
}

// Two 2 KB files from the fuzz corpus on which GDCM's series scan spends
// 19 s of CPU (release build, this machine): the bound ends it.
TEST_F(ChildDicomTest, ASeriesScanThatRunsOnIsEndedAtTheBound) {
  std::ifstream in(std::string(THINVOL_FUZZ_CORPUS_DIR) + "/fuzz_dicom_folder/gdcm_slow_scan",
                   std::ios::binary);
  const std::string input{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_GT(input.size(), 3u);
  ASSERT_EQ(input[0] & 1, 0);  // the target's framing: a folder of two files
  const std::string files = input.substr(1);
  const std::size_t n = std::size_t(std::uint8_t(files[0])) | std::size_t(std::uint8_t(files[1])) << 8;
  std::filesystem::create_directories(path("series"));
  writeFile("series/slice_0000.dcm", files.substr(2, n));
  writeFile("series/slice_0001.dcm", files.substr(2 + n));
  VolumeLoadOptions o;
  o.readerSeconds = 2;
  const auto t0 = std::chrono::steady_clock::now();
  auto r = loadVolume(path("series"), o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message(), path("series").string() +
                                     ": the DICOM reader did not finish within 2 s (a damaged or "
                                     "hostile file)");
  EXPECT_LT(test::secondsSince(t0), 6.0);
}

}  // namespace
}  // namespace thinvol
