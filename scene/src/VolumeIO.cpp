// Volume files through ITK (see VolumeIO.hpp): the entry point, the
// single-file formats with their size checks, and the raw reader.
//
// Order of work for every file: ITK reads the header only
// (ReadImageInformation); we validate geometry and type; we compare the
// declared voxel bytes with what the file can hold and with the memory
// budget; only then is the Volume allocated and ITK reads into it.
#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <new>
#include <string>
#include <vector>

#include <itkGDCMImageIO.h>
#include <itkImageIOFactory.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>
#include <itkTIFFImageIO.h>

#include "ChildRead.hpp"
#include "LibraryOutput.hpp"
#include "scene/ReaderCrash.hpp"
#include "SourceFactories.hpp"
#include "VolumeIOInternal.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol {

namespace {

using namespace volio;

enum class Format { Nrrd, Nifti, Meta, Tiff, Dicom, Unknown };

std::string lowerFileName(const std::filesystem::path& path) {
  std::string name = path.filename().string();
  for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
  return name;
}

bool endsWith(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Format formatFromName(const std::string& lower) {
  for (auto ext : {".nrrd", ".nhdr"})
    if (endsWith(lower, ext)) return Format::Nrrd;
  for (auto ext : {".nii", ".nii.gz", ".hdr", ".img", ".img.gz"})
    if (endsWith(lower, ext)) return Format::Nifti;
  for (auto ext : {".mha", ".mhd"})
    if (endsWith(lower, ext)) return Format::Meta;
  for (auto ext : {".tif", ".tiff"})
    if (endsWith(lower, ext)) return Format::Tiff;
  if (endsWith(lower, ".dcm")) return Format::Dicom;
  return Format::Unknown;
}

const char* formatName(Format f) {
  switch (f) {
    case Format::Nrrd:
      return "NRRD";
    case Format::Nifti:
      return "NIfTI";
    case Format::Meta:
      return "MetaImage";
    case Format::Tiff:
      return "TIFF";
    case Format::Dicom:
      return "DICOM";
    case Format::Unknown:
      break;
  }
  return "volume";
}

itk::ImageIOBase::Pointer makeIO(Format f) {
  switch (f) {
    case Format::Nrrd:
      return itk::NrrdImageIO::New().GetPointer();
    case Format::Nifti:
      return itk::NiftiImageIO::New().GetPointer();
    case Format::Meta:
      return itk::MetaImageIO::New().GetPointer();
    case Format::Tiff:
      return itk::TIFFImageIO::New().GetPointer();
    case Format::Dicom:
      return itk::GDCMImageIO::New().GetPointer();
    case Format::Unknown:
      break;
  }
  return nullptr;
}

Format formatOfIO(itk::ImageIOBase* io) {
  if (dynamic_cast<itk::NrrdImageIO*>(io)) return Format::Nrrd;
  if (dynamic_cast<itk::NiftiImageIO*>(io)) return Format::Nifti;
  if (dynamic_cast<itk::MetaImageIO*>(io)) return Format::Meta;
  if (dynamic_cast<itk::TIFFImageIO*>(io)) return Format::Tiff;
  if (dynamic_cast<itk::GDCMImageIO*>(io)) return Format::Dicom;
  return Format::Unknown;
}

// Checks that the gzip stream starting at fileOffset of dataPath inflates to
// at least skip + declared bytes, without storing them. NrrdIO reports a
// short or damaged stream itself but leaks on that path, so for NRRD the
// trailer's size field (uncompressed size mod 2^32) is enough as a fast test,
// and only a mismatch (truncation, or a multi-member stream) costs an
// inflating pass. niftilib instead pads a short or damaged stream with zeros
// and reports success, so for NIfTI (wholeStream) we always inflate the whole
// stream, which also verifies its CRC.
Result<void> checkGzipLength(const std::filesystem::path& dataPath, std::uint64_t fileOffset,
                             const std::string& where, std::uint64_t skip, std::uint64_t declared,
                             bool wholeStream) {
  std::uint64_t expected = 0;
  if (__builtin_add_overflow(skip, declared, &expected)) expected = UINT64_MAX;
  std::uint64_t size = fileSize(dataPath);
  if (!wholeStream) {
    std::ifstream in(dataPath, std::ios::binary);
    unsigned char trailer[4] = {0, 0, 0, 0};
    if (size >= fileOffset + 4 && in.seekg(std::streamoff(size - 4)) &&
        in.read(reinterpret_cast<char*>(trailer), 4)) {
      std::uint32_t isize = std::uint32_t(trailer[0]) | std::uint32_t(trailer[1]) << 8 |
                            std::uint32_t(trailer[2]) << 16 | std::uint32_t(trailer[3]) << 24;
      if (isize == std::uint32_t(expected & 0xffffffffu)) return {};
    }
  }
  int fd = ::open(dataPath.c_str(), O_RDONLY);
  if (fd < 0) return ioError(where, std::string("cannot open: ") + std::strerror(errno));
  if (::lseek(fd, off_t(fileOffset), SEEK_SET) < 0) {
    ::close(fd);
    return ioError(where, std::string("cannot seek: ") + std::strerror(errno));
  }
  gzFile gz = gzdopen(fd, "rb");  // owns fd from here on
  if (!gz) {
    ::close(fd);
    return ioError(where, "cannot open the gzip stream");
  }
  std::vector<char> buffer(1u << 18);
  std::uint64_t total = 0;
  bool damaged = false;
  while (wholeStream || total < expected) {
    int n = gzread(gz, buffer.data(), unsigned(buffer.size()));
    if (n < 0) damaged = true;
    if (n <= 0) break;
    total += std::uint64_t(n);
  }
  gzclose(gz);
  if (damaged && total >= expected)
    return badInput(where, "damaged gzip stream (its data or checksum is corrupt)");
  if (total >= expected) return {};
  std::uint64_t held = total > skip ? total - skip : 0;
  return badInput(where, std::string("truncated: header declares ") + std::to_string(declared) +
                             " bytes of voxel data, " + (damaged ? "the damaged " : "the ") +
                             "gzip stream holds " + std::to_string(held));
}


// NRRD: the data is attached after the blank line or in the files "data
// file" names (guardNrrdHeader found them); "encoding" says whether it is
// compressed.
Result<void> checkNrrdData(const std::filesystem::path& path, const std::string& where,
                           const ImageInfo& info, const NrrdFields& header) {
  const std::vector<HeaderLine>& lines = header.lines;
  const HeaderLine* enc = findField(lines, {"encoding"});
  std::string encoding = enc ? lower(enc->value) : "raw";
  const HeaderLine* skipField = findField(lines, {"byte skip", "byteskip"});
  long long byteSkip = skipField ? std::atoll(skipField->value.c_str()) : 0;
  const bool compressed = encoding == "gzip" || encoding == "gz" || encoding == "bzip2" ||
                          encoding == "bz2";
  if (header.listed) {
    // LIST and "fmt min max step" spread the data over several files:
    // together they hold at least the raw data (or a compressed stream of
    // it) after each one's byte skip.
    std::uint64_t available = totalFileBytes(header.dataFiles);
    const std::uint64_t skips =
        byteSkip > 0 && !compressed ? std::uint64_t(byteSkip) * header.dataFiles.size() : 0;
    available = available > skips ? available - skips : 0;
    if (compressed) return checkCompressed(where, info.fileBytes, available);
    return checkUncompressed(where, info.fileBytes, available);
  }
  std::filesystem::path dataPath = path;
  std::uint64_t offset = 0;
  if (!header.dataFiles.empty()) {
    dataPath = header.dataFiles.front();
  } else {
    if (header.headerEnd == std::string::npos) {
      // No end of header within the whole file: there is no data at all.
      if (header.text.size() < kHeaderScanLimit)
        return checkUncompressed(where, info.fileBytes, 0);
      return {};  // a header longer than 1 MiB: leave it to the budget check
    }
    offset = header.headerEnd;
  }
  std::uint64_t size = fileSize(dataPath);
  std::uint64_t skip = byteSkip > 0 && !compressed ? std::uint64_t(byteSkip) : 0;
  std::uint64_t available = size > offset + skip ? size - offset - skip : 0;
  if (encoding == "gzip" || encoding == "gz") {
    TV_TRY(checkCompressed(where, info.fileBytes, available));
    // "byte skip" counts decompressed bytes here; -1 (data at the end)
    // cannot be checked without inflating twice.
    if (byteSkip < 0) return {};
    return checkGzipLength(dataPath, offset, where, std::uint64_t(byteSkip), info.fileBytes, false);
  }
  if (encoding == "bzip2" || encoding == "bz2")
    return checkCompressed(where, info.fileBytes, available);
  if (encoding == "ascii" || encoding == "text" || encoding == "txt")
    return checkUncompressed(where, info.voxels, available);  // at least a digit per value
  if (encoding == "hex") {                                    // two digits per byte
    std::uint64_t digits = 0;
    if (__builtin_mul_overflow(info.fileBytes, std::uint64_t(2), &digits)) digits = UINT64_MAX;
    return checkUncompressed(where, digits, available);
  }
  return checkUncompressed(where, info.fileBytes, available);
}

// MetaImage: ITK tells where the data is; the header text tells where the
// attached data starts and how large the compressed stream claims to be
// (MetaIO allocates that claim before reading).
Result<void> checkMetaData(const std::filesystem::path& path, const std::string& where,
                           const ImageInfo& info, itk::MetaImageIO& io,
                           const std::vector<std::filesystem::path>& dataFiles) {
  MetaImage* meta = io.GetMetaImagePointer();
  if (!meta) return {};
  std::string text = readPrefix(path, kHeaderScanLimit);
  std::size_t unused = 0;
  std::vector<HeaderLine> lines = headerLines(text, '=', &unused, "elementdatafile");
  const HeaderLine* dataLine = findField(lines, {"elementdatafile"});
  std::string dataName = meta->ElementDataFileName();
  std::filesystem::path dataPath = path;
  std::uint64_t offset = 0;
  if (lower(dataName) == "local") {
    if (!dataLine) return {};
    offset = dataLine->end;
  } else {
    if (dataName.rfind("LIST", 0) == 0 || dataName.find('%') != std::string::npos ||
        dataName.find_first_of(" \t") != std::string::npos) {
      // Slices in several files (guardMetaHeader found them): together
      // they hold at least the data.
      const std::uint64_t available = totalFileBytes(dataFiles);
      if (meta->CompressedData()) return checkCompressed(where, info.fileBytes, available);
      return checkUncompressed(where, meta->BinaryData() ? info.fileBytes : info.voxels, available);
    }
    dataPath = besideHeader(path, dataName);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(dataPath, ec))
      return badInput(where, "data file '" + dataName + "' named by the header is missing");
  }
  std::uint64_t size = fileSize(dataPath);
  std::uint64_t skip = meta->HeaderSize() > 0 ? std::uint64_t(meta->HeaderSize()) : 0;
  std::uint64_t available = size > offset + skip ? size - offset - skip : 0;
  if (meta->CompressedData()) {
    if (const HeaderLine* c = findField(lines, {"compresseddatasize"})) {
      unsigned long long claimed = std::strtoull(c->value.c_str(), nullptr, 10);
      if (claimed > available)
        return badInput(where, "truncated: header declares " + std::to_string(claimed) +
                                   " bytes of compressed data, file holds " +
                                   std::to_string(available));
    }
    return checkCompressed(where, info.fileBytes, available);
  }
  if (!meta->BinaryData()) return checkUncompressed(where, info.voxels, available);
  return checkUncompressed(where, info.fileBytes, available);
}

// NIfTI-1: the data of a .nii starts at vox_offset; a .hdr has its data in
// the .img beside it.
Result<void> checkNiftiData(const std::filesystem::path& path, const std::string& where,
                            const ImageInfo& info) {
  std::string name = lowerFileName(path);
  std::filesystem::path dataPath = path;
  bool singleFile = endsWith(name, ".nii") || endsWith(name, ".nii.gz");
  if (endsWith(name, ".hdr")) {
    std::filesystem::path img = path;
    img.replace_extension(".img");
    std::error_code ec;
    if (!std::filesystem::exists(img, ec)) img += ".gz";
    dataPath = img;
  }
  bool compressed = isGzip(dataPath);
  auto layout = guardNiftiHeader(where, niftiHeaderBytes(path));
  if (!layout) return layout.error();
  std::uint64_t perVoxel = layout->bytesPerVoxel ? layout->bytesPerVoxel : info.componentBytes;
  auto declared = checkedProduct(where, info.voxels, perVoxel, 1, 1);
  if (!declared.ok()) return declared.error();
  double off = layout->voxOffset;
  if (singleFile) off = std::max(off, 352.0);
  std::uint64_t offset = std::uint64_t(off);
  if (compressed) {
    TV_TRY(checkCompressed(where, *declared, fileSize(dataPath)));
    return checkGzipLength(dataPath, 0, where, offset, *declared, true);
  }
  std::uint64_t size = fileSize(dataPath);
  return checkUncompressed(where, *declared, size > offset ? size - offset : 0);
}

Result<Volume> loadRaw(const std::filesystem::path& path, const RawVolumeSpec& spec,
                       const VolumeLoadOptions& options) {
  const std::string where = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return badInput(where, "a raw volume is one file, not a folder");
  for (int i = 0; i < 3; ++i)
    if (spec.dims[i] <= 0)
      return badInput(where, "invalid raw dimensions " + std::to_string(spec.dims.x) + "x" +
                                 std::to_string(spec.dims.y) + "x" + std::to_string(spec.dims.z) +
                                 ": each must be positive");
  std::array<std::uint64_t, 3> dims{std::uint64_t(spec.dims.x), std::uint64_t(spec.dims.y),
                                    std::uint64_t(spec.dims.z)};
  TV_TRY(checkGeometry(where, dims, spec.spacing, spec.origin, glm::dmat3(1.0)));
  auto declared = checkedProduct(where, dims[0], dims[1], dims[2], bytesPerVoxel(spec.type));
  if (!declared.ok()) return declared.error();
  std::uint64_t size = fileSize(path);
  std::uint64_t available = size > spec.headerBytes ? size - spec.headerBytes : 0;
  if (available < *declared)
    return badInput(where, "truncated: --dims and --type declare " + std::to_string(*declared) +
                               " bytes of voxel data after " + std::to_string(spec.headerBytes) +
                               " header bytes, file holds " + std::to_string(available));
  TV_TRY(checkBudget(where, *declared, options));

  Volume volume(spec.dims, spec.type);
  volume.setSpacing(spec.spacing);
  volume.setOrigin(spec.origin);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return ioError(where, std::string("cannot open: ") + std::strerror(errno));
  bool ok = ::fseeko(f, off_t(spec.headerBytes), SEEK_SET) == 0;
  std::span<std::byte> out = volume.bytes();
  std::size_t done = 0;
  while (ok && done < out.size()) {
    std::size_t n = std::fread(out.data() + done, 1, out.size() - done, f);
    if (n == 0) ok = false;
    done += n;
  }
  int err = errno;
  std::fclose(f);
  if (!ok) return ioError(where, std::string("cannot read the voxel data: ") + std::strerror(err));
  std::size_t bpv = bytesPerVoxel(spec.type);
  if (bpv > 1 && spec.bigEndian != (std::endian::native == std::endian::big)) {
    for (std::size_t i = 0; i < out.size(); i += bpv)
      std::reverse(out.data() + i, out.data() + i + bpv);
  }
  volume.updateStatistics();
  return volume;
}

Result<Volume> loadFileInProcess(const std::filesystem::path& path,
                                 const VolumeLoadOptions& options) {
  const std::string where = path.string();
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) return ioError(where, std::string("cannot open: ") + std::strerror(errno));
  }
  if (fileSize(path) == 0) return badInput(where, "empty file");
  const std::string name = lowerFileName(path);
  Format format = formatFromName(name);
  itk::ImageIOBase::Pointer io = makeIO(format);
  if (!io) {
    // No telling extension: let the registered IOs sniff the content.
    io = itk::ImageIOFactory::CreateImageIO(where.c_str(), itk::IOFileModeEnum::ReadMode);
    if (!io) {
      std::string ext = path.extension().string();
      return badInput(where, "unknown volume format '" + ext +
                                 "' (use .nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd, .tif, a DICOM or "
                                 "TIFF folder, or a raw file with --dims/--type)");
    }
    format = formatOfIO(io);
  }
  const std::string kind = formatName(format);
  // Our checks first: the headers ITK's readers abort or hang on.
  if (format == Format::Nifti) {
    auto nifti = guardNiftiHeader(where, niftiHeaderBytes(path));
    if (!nifti) return nifti.error();
  }
  NrrdFields nrrd;
  std::vector<std::filesystem::path> metaFiles;
  if (format == Format::Nrrd) {
    auto fields = guardNrrdHeader(path, where);
    if (!fields) return fields.error();
    nrrd = std::move(*fields);
  }
  if (format == Format::Meta) {
    auto files = guardMetaHeader(path, where);
    if (!files) return files.error();
    metaFiles = std::move(*files);
  }
  if (!io->CanReadFile(where.c_str()))
    return badInput(where, std::string("not a readable ") + kind + " file (header not recognized)");
  io->SetFileName(where);
  clearTiffErrors();
  {
    detail::LibraryOutput said;  // MetaIO's and niftilib's complaints
    try {
      io->ReadImageInformation();
    } catch (const itk::ExceptionObject& e) {
      // MetaImageIO reports a parse failure with whatever errno happens to
      // hold ("numerical result out of range"), which misleads more than it
      // says; what MetaIO printed names the field.
      std::string reason = format == Format::Meta ? std::string("the header cannot be parsed")
                                                  : condenseItkMessage(e.GetDescription());
      if (const std::string line = said.firstLine(); !line.empty() && format == Format::Meta)
        reason += " (" + line + ")";
      return badInput(where, std::string("not a readable ") + kind + " file: " + reason);
    }
  }
  if (std::string e = takeTiffErrors(); !e.empty())
    return badInput(where, "not a readable TIFF file (damaged or truncated): " + e);
  auto described = describeImage(*io, where);
  if (!described.ok()) return described.error();
  const ImageInfo& info = *described;

  std::uint64_t extra = info.needsConversion ? info.fileBytes : 0;
  switch (format) {
    case Format::Nrrd:
      TV_TRY(checkNrrdData(path, where, info, nrrd));
      break;
    case Format::Meta:
      TV_TRY(checkMetaData(path, where, info, static_cast<itk::MetaImageIO&>(*io), metaFiles));
      break;
    case Format::Nifti:
      TV_TRY(checkNiftiData(path, where, info));
      extra += info.fileBytes;  // nifti_image_load reads into its own buffer first
      break;
    default:
      // TIFF and DICOM may be compressed internally (deflate, JPEG): bound
      // the expansion by the file size.
      TV_TRY(checkCompressed(where, info.fileBytes, fileSize(path)));
      break;
  }
  auto volumeBytes = checkedProduct(where, info.voxels, bytesPerVoxel(info.type), 1, 1);
  if (!volumeBytes.ok()) return volumeBytes.error();
  TV_TRY(checkBudget(where, *volumeBytes + extra, options));

  Volume volume(glm::ivec3(int(info.dims[0]), int(info.dims[1]), int(info.dims[2])), info.type);
  volume.setSpacing(info.spacing);
  volume.setOrigin(info.origin);
  volume.setDirection(info.direction);
  {
    detail::LibraryOutput said;
    try {
      readInto(*io, info, volume.bytes().data());
    } catch (const itk::ExceptionObject& e) {
      return badInput(where, std::string("cannot read the ") + kind +
                                 " voxel data: " + condenseItkMessage(e.GetDescription()));
    }
    // MetaIO says it could not read a data file and leaves the voxels
    // unread, without an exception.
    if (const std::string line = said.firstLine(); !line.empty() && format == Format::Meta)
      return badInput(where, "cannot read the MetaImage voxel data: " + line);
  }
  if (std::string e = takeTiffErrors(); !e.empty())
    return badInput(where, "cannot read the TIFF voxel data (damaged or truncated): " + e);
  volume.updateStatistics();
  return volume;
}

// DICOM files (GDCM) and files whose format only the registered readers'
// sniffing can tell (GDCM among them) are read in a bounded child process.
Result<Volume> loadFile(const std::filesystem::path& path, const VolumeLoadOptions& options) {
  const Format format = formatFromName(lowerFileName(path));
  if (format != Format::Dicom && format != Format::Unknown) return loadFileInProcess(path, options);
  const std::uint64_t inputBytes = fileSize(path);
  return detail::readInChild(path.string(), format == Format::Dicom ? "DICOM" : "ITK",
                             memoryBudget(options) + inputBytes, childSeconds(options, inputBytes),
                             [&] { return loadFileInProcess(path, options); });
}

}  // namespace

namespace {

// A chunked store read whole: the level asked for, within the budget.
Result<Volume> loadZarrLevel(const std::string& where, const VolumeLoadOptions& options) {
  SourceOptions so;
  so.cacheDir = options.cacheDir;
  so.cacheDirBytes = options.cacheDirBytes;
  auto source = source::openZarr(where, so);
  if (!source.ok()) return source.error();
  VolumeSource& s = **source;
  if (options.level < 0 || options.level >= s.levelCount())
    return badInput(where, "level " + std::to_string(options.level) +
                               " does not exist (the store has " + std::to_string(s.levelCount()) +
                               ", 0 = finest)");
  const std::uint64_t budget =
      options.maxMemoryBytes ? options.maxMemoryBytes : defaultMemoryBudget();
  auto volume = s.readLevel(options.level, budget);
  if (!volume.ok() && volume.error().code == ErrorCode::Unsupported &&
      options.level + 1 < s.levelCount())
    return Error{ErrorCode::Unsupported, where,
                 volume.error().what + "; a coarser level may fit (--level " +
                     std::to_string(options.level + 1) + ")"};
  return volume;
}

}  // namespace

Result<Volume> loadVolume(const std::filesystem::path& path, const VolumeLoadOptions& options) {
  const std::string where = path.string();
  ReadingFile reading(where);
  try {
    if (!options.raw && source::looksLikeZarr(where)) return loadZarrLevel(where, options);
    registerItkFactories();
    std::error_code ec;
    std::filesystem::file_status st = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(st)) return ioError(where, "no such file or folder");
    if (options.raw) return loadRaw(path, *options.raw, options);
    if (std::filesystem::is_directory(st)) return loadFolder(path, options);
    if (!std::filesystem::is_regular_file(st)) return badInput(where, "not a regular file");
    return loadFile(path, options);
  } catch (const itk::ExceptionObject& e) {
    return badInput(where, "cannot read: " + condenseItkMessage(e.GetDescription()));
  } catch (const std::bad_alloc&) {
    return Error{ErrorCode::Internal, where, "out of memory while loading the volume"};
  } catch (const std::exception& e) {
    return Error{ErrorCode::Internal, where, std::string("cannot read: ") + e.what()};
  }
}

}  // namespace thinvol
