// Writing volumes through ITK: the format follows the extension, every file
// is written to a temporary name and renamed into place (AtomicFile).
#include <cctype>
#include <string>

#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>
#include <itkTIFFImageIO.h>

#include "VolumeIOInternal.hpp"
#include "scene/AtomicFile.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol {

namespace volio {

namespace {

template <class T>
void writeTyped(const Volume& volume, int zBegin, int zCount, itk::ImageIOBase* io,
                const std::string& file, bool compress, const itk::MetaDataDictionary* dict) {
  using Image = itk::Image<T, 3>;
  typename Image::Pointer image = Image::New();
  glm::ivec3 dims = volume.dims();
  typename Image::RegionType region;
  region.SetSize(
      {{itk::SizeValueType(dims.x), itk::SizeValueType(dims.y), itk::SizeValueType(zCount)}});
  image->SetRegions(region);
  glm::dvec3 spacing = volume.spacing();
  glm::dvec3 origin = volume.indexToPhysical(glm::dvec3(0, 0, zBegin));
  glm::dmat3 d = volume.direction();
  typename Image::SpacingType s;
  typename Image::PointType o;
  typename Image::DirectionType dir;
  for (int r = 0; r < 3; ++r) {
    s[r] = spacing[r];
    o[r] = origin[r];
    for (int c = 0; c < 3; ++c) dir(r, c) = d[c][r];  // glm is column-major
  }
  image->SetSpacing(s);
  image->SetOrigin(o);
  image->SetDirection(dir);
  if (dict) image->SetMetaDataDictionary(*dict);
  // Wrap our voxels without copying; the writer only reads them.
  std::size_t sliceVoxels = std::size_t(dims.x) * std::size_t(dims.y);
  const T* first =
      reinterpret_cast<const T*>(volume.bytes().data()) + sliceVoxels * std::size_t(zBegin);
  image->GetPixelContainer()->SetImportPointer(const_cast<T*>(first),
                                               sliceVoxels * std::size_t(zCount), false);
  auto writer = itk::ImageFileWriter<Image>::New();
  writer->SetInput(image);
  writer->SetImageIO(io);
  writer->SetFileName(file);
  writer->SetUseCompression(compress);
  writer->Update();
}

}  // namespace

void writeSlab(const Volume& volume, int zBegin, int zCount, itk::ImageIOBase* io,
               const std::string& file, bool compress, const itk::MetaDataDictionary* dict) {
  switch (volume.type()) {
    case VoxelType::U8:
      writeTyped<std::uint8_t>(volume, zBegin, zCount, io, file, compress, dict);
      break;
    case VoxelType::I16:
      writeTyped<std::int16_t>(volume, zBegin, zCount, io, file, compress, dict);
      break;
    case VoxelType::U16:
      writeTyped<std::uint16_t>(volume, zBegin, zCount, io, file, compress, dict);
      break;
    case VoxelType::F32:
      writeTyped<float>(volume, zBegin, zCount, io, file, compress, dict);
      break;
  }
}

}  // namespace volio

namespace {

bool endsWith(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Result<void> saveVolume(const Volume& volume, const std::filesystem::path& path, bool compress) {
  const std::string where = path.string();
  std::string name = path.filename().string();
  for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
  // Detached headers (.nhdr, .mhd) name their data file inside the header;
  // a temporary name would end up there, and two renames are not one atomic
  // step. We write only the single-file variants.
  if (endsWith(name, ".nhdr") || endsWith(name, ".mhd"))
    return badInput(where,
                    "detached-header formats (.nhdr, .mhd) are not written, so that the "
                    "file appears atomically; use .nrrd or .mha");
  itk::ImageIOBase::Pointer io;
  if (endsWith(name, ".nrrd")) {
    io = itk::NrrdImageIO::New().GetPointer();
  } else if (endsWith(name, ".nii") || endsWith(name, ".nii.gz")) {
    // NIfTI compresses by name: .nii.gz always, .nii never.
    io = itk::NiftiImageIO::New().GetPointer();
  } else if (endsWith(name, ".mha")) {
    io = itk::MetaImageIO::New().GetPointer();
  } else if (endsWith(name, ".tif") || endsWith(name, ".tiff")) {
    auto tiff = itk::TIFFImageIO::New();
    // Deflate is lossless for every voxel type (PackBits gains little, JPEG loses).
    if (compress) tiff->SetCompressionToDeflate();
    io = tiff.GetPointer();
  } else {
    std::string ext = path.extension().string();
    return badInput(where,
                    "unknown volume format '" + ext + "' (use .nrrd, .nii, .nii.gz, .mha, .tif)");
  }
  if (volume.empty()) return badInput(where, "nothing to save: the volume is empty");
  volio::registerItkFactories();
  return writeFileAtomically(path, [&](const std::filesystem::path& tmp) -> Result<void> {
    try {
      volio::writeSlab(volume, 0, volume.dims().z, io, tmp.string(), compress, nullptr);
    } catch (const itk::ExceptionObject& e) {
      return ioError(where, "cannot write: " + volio::condenseItkMessage(e.GetDescription()));
    } catch (const std::exception& e) {
      return ioError(where, std::string("cannot write: ") + e.what());
    }
    return {};
  });
}

}  // namespace thinvol
