// Folders of slices: a DICOM series (GDCM finds and orders it) or a stack of
// 2-D TIFFs ordered by name. Each slice's header is read and checked before
// the volume is allocated; then every slice is read into its place.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkMetaDataObject.h>
#include <itkTIFFImageIO.h>

#include "ChildRead.hpp"
#include "VolumeIOInternal.hpp"
#include "scene/AtomicFile.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol {

namespace {

using namespace volio;

enum class SliceKind { Tiff, Dicom };

struct SliceFile {
  std::string path;
  std::string name;  // for messages
  itk::ImageIOBase::Pointer io;
  ImageInfo info;
  std::uint64_t z = 0;  // first slice of this file in the volume
};

Error inSlice(Error e, const std::string& where, const std::string& name) {
  e.what = "slice '" + name + "': " + e.what;
  e.where = where;
  return e;
}

Result<Volume> loadSlices(const std::string& where, const std::vector<std::string>& files,
                          SliceKind kind, const VolumeLoadOptions& options) {
  const char* kindName = kind == SliceKind::Dicom ? "DICOM" : "TIFF";
  std::vector<SliceFile> slices;
  slices.reserve(files.size());
  std::uint64_t totalFileBytes = 0, totalDeclared = 0, nz = 0, maxStaging = 0;
  for (const std::string& file : files) {
    SliceFile s;
    s.path = file;
    s.name = std::filesystem::path(file).filename().string();
    if (kind == SliceKind::Dicom)
      s.io = itk::GDCMImageIO::New().GetPointer();
    else
      s.io = itk::TIFFImageIO::New().GetPointer();
    if (!s.io->CanReadFile(file.c_str()))
      return badInput(where, "slice '" + s.name + "': not a readable " + kindName + " file");
    s.io->SetFileName(file);
    clearTiffErrors();
    try {
      s.io->ReadImageInformation();
    } catch (const itk::ExceptionObject& e) {
      return badInput(where, "slice '" + s.name + "': not a readable " + kindName +
                                 " file: " + condenseItkMessage(e.GetDescription()));
    }
    if (std::string e = takeTiffErrors(); !e.empty())
      return badInput(
          where, "slice '" + s.name + "': not a readable TIFF file (damaged or truncated): " + e);
    auto info = describeImage(*s.io, where);
    if (!info.ok()) return inSlice(info.error(), where, s.name);
    s.info = *info;
    if (!slices.empty()) {
      const ImageInfo& first = slices.front().info;
      if (s.info.dims[0] != first.dims[0] || s.info.dims[1] != first.dims[1])
        return badInput(where, "slice '" + s.name + "' is " + std::to_string(s.info.dims[0]) + "x" +
                                   std::to_string(s.info.dims[1]) + ", slice '" +
                                   slices.front().name + "' is " + std::to_string(first.dims[0]) +
                                   "x" + std::to_string(first.dims[1]));
      // Later slices are converted to the first one's voxel type.
      s.info.type = first.type;
      s.info.needsConversion = !isNativeType(s.info.component, s.info.type);
    }
    if (kind == SliceKind::Dicom && s.info.dims[2] > 1 && files.size() > 1)
      return Error{ErrorCode::Unsupported, where,
                   "slice '" + s.name + "' holds " + std::to_string(s.info.dims[2]) +
                       " frames; a series of multi-frame files is not supported"};
    s.z = nz;
    nz += s.info.dims[2];
    totalFileBytes += fileSize(file);
    totalDeclared += s.info.fileBytes;
    if (s.info.needsConversion) maxStaging = std::max(maxStaging, s.info.fileBytes);
    slices.push_back(std::move(s));
  }
  const ImageInfo& first = slices.front().info;
  std::array<std::uint64_t, 3> dims{first.dims[0], first.dims[1], nz};
  // Slices may be compressed (deflate TIFF, JPEG DICOM): bound the expansion.
  TV_TRY(checkCompressed(where, totalDeclared, totalFileBytes));

  glm::dvec3 spacing = first.spacing;
  glm::dvec3 origin(0.0);
  glm::dmat3 direction(1.0);
  if (kind == SliceKind::Dicom) {
    origin = first.origin;
    direction = first.direction;
    if (slices.size() > 1) {
      // GDCM orders the files along the slice normal; the spacing is the mean
      // step between slice positions along it, as ITK's series reader has it.
      glm::dvec3 normal = direction[2];
      double along = glm::dot(slices.back().info.origin - first.origin, normal);
      double step = std::abs(along) / double(slices.size() - 1);
      if (step > 1e-9) {
        spacing.z = step;
        if (along < 0) direction[2] = -normal;
      }
    }
  } else {
    spacing.z = first.dims[2] > 1 ? first.spacing.z : 1.0;  // TIFF keeps no slice distance
  }
  TV_TRY(checkGeometry(where, dims, spacing, origin, direction));
  auto volumeBytes = checkedProduct(where, dims[0], dims[1], dims[2], bytesPerVoxel(first.type));
  if (!volumeBytes.ok()) return volumeBytes.error();
  TV_TRY(checkBudget(where, *volumeBytes + maxStaging, options));

  Volume volume{
      glm::ivec3(static_cast<int>(dims[0]), static_cast<int>(dims[1]), static_cast<int>(dims[2])),
      first.type};
  volume.setSpacing(spacing);
  volume.setOrigin(origin);
  volume.setDirection(direction);
  std::size_t sliceBytes = std::size_t(dims[0] * dims[1]) * bytesPerVoxel(first.type);
  for (SliceFile& s : slices) {
    clearTiffErrors();
    try {
      readInto(*s.io, s.info, volume.bytes().data() + sliceBytes * s.z);
    } catch (const itk::ExceptionObject& e) {
      return badInput(where, "slice '" + s.name + "': cannot read the " + kindName +
                                 " voxel data: " + condenseItkMessage(e.GetDescription()));
    }
    if (std::string e = takeTiffErrors(); !e.empty())
      return badInput(where, "slice '" + s.name +
                                 "': cannot read the TIFF voxel data (damaged or truncated): " + e);
    s.io = nullptr;  // release GDCM's copy of the file early
  }
  volume.updateStatistics();
  return volume;
}

std::vector<std::string> dicomSeriesFiles(const std::string& folder) {
  std::vector<std::string> best;
  try {
    auto names = itk::GDCMSeriesFileNames::New();
    // Series details split a series that mixes orientations or sizes, which
    // could not be stacked into one volume anyway.
    names->SetUseSeriesDetails(true);
    names->SetDirectory(folder);
    for (const std::string& uid : names->GetSeriesUIDs()) {
      std::vector<std::string> files = names->GetFileNames(uid);
      // Several series in one folder: take the largest.
      if (files.size() > best.size()) best = std::move(files);
    }
  } catch (const itk::ExceptionObject&) {
    best.clear();  // no readable DICOM here; try TIFF
  }
  return best;
}

std::vector<std::string> tiffFiles(const std::filesystem::path& folder) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.' || !entry.is_regular_file(ec)) continue;
    std::string lowerName = name;
    for (char& c : lowerName) c = char(std::tolower(static_cast<unsigned char>(c)));
    std::string ext = std::filesystem::path(lowerName).extension().string();
    if (ext == ".tif" || ext == ".tiff") names.push_back(name);
  }
  std::sort(names.begin(), names.end(), naturalLess);
  std::vector<std::string> paths;
  for (const std::string& n : names) paths.push_back((folder / n).string());
  return paths;
}

}  // namespace

namespace volio {

Result<Volume> loadFolder(const std::filesystem::path& folder, const VolumeLoadOptions& options) {
  const std::string where = folder.string();
  // GDCM looks at every file of the folder and reads the series it finds in
  // a bounded child (ChildRead.hpp); "no series" comes back as this text.
  static const std::string kNoSeries = "\x01no DICOM series";
  std::uint64_t inputBytes = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
    if (entry.is_regular_file(ec)) inputBytes += fileSize(entry.path());
  auto dicom = detail::readInChild(where, "DICOM", memoryBudget(options) + inputBytes,
                                   childSeconds(options, inputBytes), [&]() -> Result<Volume> {
                                     std::vector<std::string> files = dicomSeriesFiles(where);
                                     if (files.empty()) return badInput(where, kNoSeries);
                                     return loadSlices(where, files, SliceKind::Dicom, options);
                                   });
  if (dicom.ok() || dicom.error().what != kNoSeries) return dicom;
  std::vector<std::string> tiffs = tiffFiles(folder);
  if (!tiffs.empty()) return loadSlices(where, tiffs, SliceKind::Tiff, options);
  return badInput(where, "folder holds neither a DICOM series nor .tif/.tiff slices");
}

}  // namespace volio

Result<void> saveVolumeSlices(const Volume& volume, const std::filesystem::path& folder,
                              SliceFormat format) {
  const std::string where = folder.string();
  if (volume.empty()) return badInput(where, "nothing to save: the volume is empty");
  if (format == SliceFormat::Dicom && volume.type() == VoxelType::F32)
    return Error{ErrorCode::Unsupported, where,
                 "DICOM slices need integer voxels (uint8, int16, uint16); this volume is float32"};
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) return ioError(where, "cannot create the folder: " + ec.message());
  volio::registerItkFactories();
  int nz = volume.dims().z;
  int digits = std::max(4, int(std::to_string(std::max(nz - 1, 0)).size()));
  // One GDCMImageIO for the whole series: it generates the study, series and
  // frame-of-reference UIDs once and reuses them for every slice it writes.
  itk::GDCMImageIO::Pointer dicomIO = itk::GDCMImageIO::New();
  for (int z = 0; z < nz; ++z) {
    std::string number = std::to_string(z);
    number.insert(0, std::size_t(std::max(0, digits - int(number.size()))), '0');
    std::filesystem::path file = folder / (std::string("slice_") + number +
                                           (format == SliceFormat::Dicom ? ".dcm" : ".tif"));
    auto r = writeFileAtomically(file, [&](const std::filesystem::path& tmp) -> Result<void> {
      try {
        if (format == SliceFormat::Tiff) {
          auto io = itk::TIFFImageIO::New();
          volio::writeSlab(volume, z, 1, io, tmp.string(), false, nullptr);
        } else {
          itk::MetaDataDictionary dict;
          char buf[64];
          // CT storage keeps the image plane module (position, orientation)
          // that readers need to stack the slices; secondary capture drops it.
          itk::EncapsulateMetaData<std::string>(dict, "0008|0060", "CT");
          itk::EncapsulateMetaData<std::string>(dict, "0020|0013", std::to_string(z + 1));
          std::snprintf(buf, sizeof buf, "%.10g", volume.spacing().z);
          itk::EncapsulateMetaData<std::string>(dict, "0018|0050", buf);
          itk::EncapsulateMetaData<std::string>(dict, "0018|0088", buf);
          itk::EncapsulateMetaData<std::string>(dict, "0008|103e", "thinvol");
          volio::writeSlab(volume, z, 1, dicomIO, tmp.string(), false, &dict);
        }
      } catch (const itk::ExceptionObject& e) {
        return ioError(file.string(),
                       "cannot write: " + volio::condenseItkMessage(e.GetDescription()));
      }
      return {};
    });
    if (!r.ok()) return r;
  }
  return {};
}

}  // namespace thinvol
