// Pieces shared by VolumeIO.cpp (single files, raw, saving) and
// VolumeIOSeries.cpp (folders: DICOM series and TIFF stacks). Private to scene.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include <itkImageIOBase.h>
#include <itkMetaDataDictionary.h>

#include "scene/Result.hpp"
#include "scene/Volume.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol::volio {

// Registers the ITK IO factories we link (NRRD, NIfTI, MetaImage, TIFF,
// GDCM) once per process; safe to call from several threads.
void registerItkFactories();

// Errors libtiff reported on this thread since the last clear (the first
// one, as one line; empty when none). See VolumeIOCommon.cpp for why.
void clearTiffErrors();
std::string takeTiffErrors();

// One short lower-case line from an ITK exception: ITK descriptions carry the
// class name, an object address and, for NRRD, a whole biff error stack.
std::string condenseItkMessage(const char* description);

// "512 bytes", "3.0 KiB", "17.2 GiB".
std::string formatBytes(std::uint64_t bytes);

// What a header declares, checked: the geometry is valid for a Volume and the
// voxels are scalar. dims are at most INT32_MAX each.
struct ImageInfo {
  std::array<std::uint64_t, 3> dims{1, 1, 1};
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  glm::dmat3 direction{1.0};
  itk::IOComponentEnum component = itk::IOComponentEnum::UNKNOWNCOMPONENTTYPE;
  std::size_t componentBytes = 0;  // in the file, as ITK reports it
  std::uint64_t voxels = 0;
  std::uint64_t fileBytes = 0;  // voxels * componentBytes
  VoxelType type = VoxelType::U8;
  bool needsConversion = false;  // the file type differs from `type`
};

// Validates the information an ImageIOBase read (ReadImageInformation done).
Result<ImageInfo> describeImage(const itk::ImageIOBase& io, const std::string& where);

// Checks dims, spacing, origin and direction; shared by raw and ITK paths.
Result<void> checkGeometry(const std::string& where, const std::array<std::uint64_t, 3>& dims,
                           glm::dvec3 spacing, glm::dvec3 origin, const glm::dmat3& direction);

// a * b * c * d with overflow detection.
Result<std::uint64_t> checkedProduct(const std::string& where, std::uint64_t a, std::uint64_t b,
                                     std::uint64_t c, std::uint64_t d);

// options.maxMemoryBytes, or defaultMemoryBudget() when it is 0.
std::uint64_t memoryBudget(const VolumeLoadOptions& options);
// The time bound of a read in a child: options.readerSeconds or the default.
double childSeconds(const VolumeLoadOptions& options, std::uint64_t inputBytes);
// needed > budget: "volume needs X, more than the memory budget of Y (--max-memory)".
Result<void> checkBudget(const std::string& where, std::uint64_t needed,
                         const VolumeLoadOptions& options);
// Uncompressed data must be present in full.
Result<void> checkUncompressed(const std::string& where, std::uint64_t declared,
                               std::uint64_t available);
// Compressed data cannot expand by more than kMaxCompressionRatio.
Result<void> checkCompressed(const std::string& where, std::uint64_t declared,
                             std::uint64_t compressedBytes);

// True when ITK component type c is stored as VoxelType t without conversion.
bool isNativeType(itk::IOComponentEnum c, VoxelType t);

// Converts count values of ITK component type `from` at src into `to` at dst
// (rounded and clamped for integer targets).
void convertVoxels(const void* src, itk::IOComponentEnum from, std::size_t count, VoxelType to,
                   std::byte* dst);

// Reads the whole image an ImageIOBase describes into dst (info.voxels
// voxels of info.type), converting through a staging buffer when needed.
// ITK exceptions propagate (the caller turns them into one line).
void readInto(itk::ImageIOBase& io, const ImageInfo& info, std::byte* dst);

// Regular file size, or 0 when it cannot be read.
std::uint64_t fileSize(const std::filesystem::path& path);

// The first `limit` bytes of a file (fewer when it is shorter or unreadable):
// a text header lives there.
std::string readPrefix(const std::filesystem::path& path, std::size_t limit);

// "slice2" before "slice10": digit runs compare as numbers, the way a file
// manager shows the names (and the way slice exporters number them). The
// order of TIFF stack slices, for loadVolume and the lazy TIFF source alike.
bool naturalLess(const std::string& a, const std::string& b);

// Writes slices [zBegin, zBegin + zCount) of volume through io to file, with
// the physical space of that slab; dict (optional) goes to the IO (DICOM tags).
void writeSlab(const Volume& volume, int zBegin, int zCount, itk::ImageIOBase* io,
               const std::string& file, bool compress, const itk::MetaDataDictionary* dict);

// Header text (VolumeIOHeaders.cpp). A line of a text header, split at its
// first separator.
struct HeaderLine {
  std::string key;  // lower case
  std::string value;
  std::size_t end = 0;  // offset just past the line's newline
};
// Splits text into "key<sep>value" lines up to the first empty line (NRRD's
// end of header) or the end of text; MetaImage's header ends with the
// stopKey line (ElementDataFile). headerEnd: just past it (npos: no end).
std::vector<HeaderLine> headerLines(const std::string& text, char sep, std::size_t* headerEnd,
                                    std::string_view stopKey = {});
const HeaderLine* findField(const std::vector<HeaderLine>& lines,
                            std::initializer_list<std::string_view> keys);
constexpr std::size_t kHeaderScanLimit = 1u << 20;
std::string trim(std::string_view s);
std::string lower(std::string s);
bool isGzip(const std::filesystem::path& path);
// A data file a header names: relative to the header's folder.
std::filesystem::path besideHeader(const std::filesystem::path& header, const std::string& name);

// The first 540 bytes of a NIfTI header (fewer when shorter): the .nii or
// .hdr itself, gzip-compressed or not, or the .hdr beside an .img.
std::string niftiHeaderBytes(const std::filesystem::path& path);
// Before ITK reads a NIfTI-1 or NIfTI-2 header: byte order, dim (1 to 7
// axes, each 1..2^31-1), pixdim, vox_offset, and a qform / sform (when its
// code says it is used) finite, the sform invertible. ITK's reader calls
// abort() in VNL on a non-finite matrix. Returns the parts that say how
// many bytes the voxels take on disk: bitpix (ITK may report float when
// scl_slope rescales) and vox_offset (0 .. 2^50).
struct NiftiLayout {
  std::uint64_t bytesPerVoxel = 0;  // 0: unknown
  double voxOffset = 0;
};
Result<NiftiLayout> guardNiftiHeader(const std::string& where, const std::string& header);
// Before ITK reads a MetaImage header: it ends with ElementDataFile within
// 1 MiB, NDims is 1..16 (MetaIO loops over a huge one), DimSize has NDims
// sizes, ElementType is a scalar MET_ type and present (MetaIO overflows a
// buffer without it), ElementNumberOfChannels is bounded, and the data
// files it names exist (namedDataFiles): one file, a LIST (at most one name
// per voxel) or a pattern naming at most the last axis' slices.
// Returns the data files (none for LOCAL).
Result<std::vector<std::filesystem::path>> guardMetaHeader(const std::filesystem::path& path,
                                                           const std::string& where);

// The data files a header's field names (VolumeIODataFiles.cpp): one file,
// "LIST" with the names on the lines [listBegin, listEnd) of text, at most
// maxFiles, or "NAME%d FIRST LAST STEP [DIM]" with one integer conversion
// of at most two digits' width (MetaIO and NrrdIO sprintf it) naming at most
// maxFiles; every file must exist beside the header. Errors read
// "<where>: <notReadable><key> ...".
struct DataFileField {
  std::filesystem::path header;
  std::string where;
  std::string notReadable;  // "not a readable NRRD file: "
  std::string key;          // as the format spells it
  std::string value;
  const std::string& text;
  std::size_t listBegin = 0, listEnd = 0;
  std::uint64_t maxFiles = 0;
};
Result<std::vector<std::filesystem::path>> namedDataFiles(const DataFileField& field);
std::uint64_t totalFileBytes(const std::vector<std::filesystem::path>& files);
std::vector<std::string> words(const std::string& s);
// Before ITK reads an NRRD header: the magic, dimension 1..16, one size per
// axis (1..2^31-1), and the data files "data file" names (namedDataFiles,
// at most one per voxel). The header's lines come back for the size checks.
struct NrrdFields {
  std::string text;  // the first kHeaderScanLimit bytes
  std::vector<HeaderLine> lines;
  std::size_t headerEnd = std::string::npos;
  std::uint64_t voxels = 0;  // capped at 2^62
  std::vector<std::filesystem::path> dataFiles;  // empty: the data follows the header
  bool listed = false;  // LIST or a pattern
};
Result<NrrdFields> guardNrrdHeader(const std::filesystem::path& path, const std::string& where);

// A folder: a DICOM series if GDCM finds one, else a stack of 2-D TIFFs.
Result<Volume> loadFolder(const std::filesystem::path& folder, const VolumeLoadOptions& options);

}  // namespace thinvol::volio
