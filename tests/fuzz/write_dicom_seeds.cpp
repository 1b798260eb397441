// Writes the seeds of fuzz_dicom_folder into the folder given: series of
// two 8 x 6 slices as thinvol writes them (saveVolumeSlices: one CT series,
// GDCM), for each voxel type, framed the way the target reads its input.
//
//   build/fuzz/tests/fuzz/write_dicom_seeds tests/fuzz/corpus/fuzz_dicom_folder
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "scene/VolumeIO.hpp"

namespace {

std::string readAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_dicom_seeds FOLDER\n");
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() / "thinvol-dicom-seeds";
  for (thinvol::VoxelType type :
       {thinvol::VoxelType::U8, thinvol::VoxelType::I16, thinvol::VoxelType::U16}) {
    thinvol::Volume v(glm::ivec3(8, 6, 2), type);
    v.setSpacing(glm::dvec3(0.5, 0.75, 2.0));
    v.setOrigin(glm::dvec3(-10, 5, 30));
    for (int z = 0; z < 2; ++z)
      for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 8; ++x) v.setVoxel(x, y, z, double((x * 7 + y * 3 + z * 11) % 97));
    std::filesystem::remove_all(tmp);
    if (auto r = thinvol::saveVolumeSlices(v, tmp, thinvol::SliceFormat::Dicom); !r) {
      std::fprintf(stderr, "error: %s\n", r.error().message().c_str());
      return 1;
    }
    const std::string a = readAll(tmp / "slice_0000.dcm"), b = readAll(tmp / "slice_0001.dcm");
    const std::string name(thinvol::toString(type));
    std::string folder(1, '\0');
    folder += char(a.size() & 0xff);
    folder += char(a.size() >> 8);
    put(out / ("series_" + name), folder + a + b);
    put(out / ("file_" + name), std::string(1, '\1') + a);
  }
  std::filesystem::remove_all(tmp);
  return 0;
}
