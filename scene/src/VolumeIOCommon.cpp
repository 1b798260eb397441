// Shared checks and conversions of the volume readers, plus the small public
// helpers (memory budget, byte sizes). See VolumeIOInternal.hpp.
#include <dlfcn.h>
#include <unistd.h>

#include <cstdarg>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <string_view>
#include <vector>

#include <itkGDCMImageIOFactory.h>
#include <itkImageIORegion.h>
#include <itkMetaImageIOFactory.h>
#include <itkNiftiImageIOFactory.h>
#include <itkNrrdImageIOFactory.h>
#include <itkObject.h>
#include <itkTIFFImageIOFactory.h>

#include "ChildRead.hpp"
#include "VolumeIOInternal.hpp"

namespace thinvol {

std::uint64_t defaultMemoryBudget() {
  long pages = ::sysconf(_SC_PHYS_PAGES);
  long pageSize = ::sysconf(_SC_PAGESIZE);
  // sysconf can fail in odd containers; 4 GiB is a budget every machine that
  // runs a VR renderer has.
  if (pages <= 0 || pageSize <= 0) return 4ull << 30;
  return std::uint64_t(pages) * std::uint64_t(pageSize) / 2;
}

std::optional<std::uint64_t> parseByteSize(std::string_view text) {
  auto isSpace = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (!text.empty() && isSpace(text.front())) text.remove_prefix(1);
  while (!text.empty() && isSpace(text.back())) text.remove_suffix(1);
  // Digits with at most one decimal point; no sign (a negative size is an error).
  std::size_t i = 0;
  std::uint64_t whole = 0;
  bool wholeOverflow = false;
  int digits = 0;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
    unsigned d = unsigned(text[i] - '0');
    if (whole > (std::numeric_limits<std::uint64_t>::max() - d) / 10) wholeOverflow = true;
    whole = whole * 10 + d;
    ++i;
    ++digits;
  }
  std::string fraction;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
      fraction += text[i];
      ++i;
      ++digits;
    }
  }
  if (digits == 0 || wholeOverflow) return std::nullopt;
  while (i < text.size() && text[i] == ' ') ++i;
  std::string unit;
  for (; i < text.size(); ++i) unit += char(std::tolower(static_cast<unsigned char>(text[i])));
  // Memory sizes are binary by convention (as docker --memory and ulimit read
  // them): k, kb and kib all mean 1024.
  int power = -1;
  static constexpr std::string_view kPrefixes = "kmgtpe";
  if (unit.empty() || unit == "b") {
    power = 0;
  } else {
    std::size_t p = kPrefixes.find(unit[0]);
    std::string_view rest = std::string_view(unit).substr(1);
    if (p != std::string_view::npos && (rest.empty() || rest == "b" || rest == "ib"))
      power = int(p) + 1;
  }
  if (power < 0) return std::nullopt;
  bool hasFraction = fraction.find_first_not_of('0') != std::string::npos;
  if (power == 0 && hasFraction) return std::nullopt;  // no fractional bytes
  std::uint64_t scale = std::uint64_t(1) << (10 * power);
  std::uint64_t result = 0;
  if (__builtin_mul_overflow(whole, scale, &result)) return std::nullopt;
  if (hasFraction) {
    long double f = std::strtold(("0." + fraction).c_str(), nullptr);
    long double extra = std::floor(f * static_cast<long double>(scale));
    std::uint64_t add = std::uint64_t(extra);
    if (__builtin_add_overflow(result, add, &result)) return std::nullopt;
  }
  return result;
}

namespace volio {

namespace {

// libtiff's handler type (tiffio.h); ITK ships libtiff with its symbols
// prefixed "itk_" and installs no handlers of its own, so libtiff prints to
// stderr and ITK's TIFF reader carries on after some errors: a truncated
// multi-page file loads as fewer pages. We collect the messages per thread
// instead and let the reader decide.
using TiffHandler = void (*)(const char* module, const char* fmt, va_list ap);
using TiffSetHandler = TiffHandler (*)(TiffHandler);

thread_local std::string tTiffErrors;

void tiffErrorHandler(const char* module, const char* fmt, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  (void)module;  // a libtiff function name, meaningless to a user
  if (tTiffErrors.empty()) tTiffErrors = buf;
}

void tiffWarningHandler(const char*, const char*, va_list) {
  // Unknown or odd tags are common and harmless; real damage also raises an
  // error, which is what we act on.
}

void installTiffHandlers() {
  // The itk_ symbols live in libitktiff, loaded as a dependency of
  // ITKIOTIFF; ITK installs no header for them, so look them up at run time.
  auto setError =
      reinterpret_cast<TiffSetHandler>(::dlsym(RTLD_DEFAULT, "itk_TIFFSetErrorHandler"));
  auto setWarning =
      reinterpret_cast<TiffSetHandler>(::dlsym(RTLD_DEFAULT, "itk_TIFFSetWarningHandler"));
  if (setError) setError(&tiffErrorHandler);
  if (setWarning) setWarning(&tiffWarningHandler);
}

}  // namespace

void clearTiffErrors() {
  tTiffErrors.clear();
}

std::string takeTiffErrors() {
  std::string e = std::move(tTiffErrors);
  tTiffErrors.clear();
  // "Can not read TIFF directory count" -> "can not ...", but keep "TIFF".
  if (e.size() > 1 && std::islower(static_cast<unsigned char>(e[1])))
    e[0] = char(std::tolower(static_cast<unsigned char>(e[0])));
  while (!e.empty() && (e.back() == '.' || e.back() == '\n')) e.pop_back();
  return e;
}

void registerItkFactories() {
  static std::once_flag once;
  std::call_once(once, [] {
    installTiffHandlers();
    itk::NrrdImageIOFactory::RegisterOneFactory();
    itk::NiftiImageIOFactory::RegisterOneFactory();
    itk::MetaImageIOFactory::RegisterOneFactory();
    itk::TIFFImageIOFactory::RegisterOneFactory();
    itk::GDCMImageIOFactory::RegisterOneFactory();
    // ITK warnings are multi-line dumps on stderr that bypass our one-line
    // messages; every condition we care about is checked and reported here.
    itk::Object::GlobalWarningDisplayOff();
  });
}

std::string condenseItkMessage(const char* description) {
  std::string text = description ? description : "";
  // Keep the last non-empty line: NRRD's biff stacks list the most specific
  // complaint last; other IOs have one line anyway.
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    std::size_t first = line.find_first_not_of(" \t");
    if (first != std::string::npos) lines.push_back(line.substr(first));
    start = end + 1;
  }
  std::string line = lines.empty() ? std::string("unknown error") : lines.back();
  // Strip "ITK ERROR: NrrdImageIO(0x55d0c0): " and "[nrrd] _nrrdRead: " prefixes.
  for (bool changed = true; changed;) {
    changed = false;
    if (line.rfind("ITK ERROR: ", 0) == 0) {
      line = line.substr(11);
      changed = true;
    }
    if (!line.empty() && line[0] == '[') {
      std::size_t close = line.find("] ");
      if (close != std::string::npos && close < 16) {
        line = line.substr(close + 2);
        changed = true;
      }
    }
    // An identifier (optionally with "(0x...)") followed by ": ".
    std::size_t colon = line.find(": ");
    if (colon != std::string::npos && colon > 0) {
      std::string_view head(line.data(), colon);
      std::size_t paren = head.find('(');
      std::string_view name = head.substr(0, paren);
      bool ident = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':';
      });
      bool addr = paren == std::string_view::npos || head.substr(paren).rfind("(0x", 0) == 0;
      if (ident && addr && colon + 2 < line.size()) {
        line = line.substr(colon + 2);
        changed = true;
      }
    }
  }
  while (!line.empty() && (line.back() == '.' || line.back() == ':' || line.back() == ' '))
    line.pop_back();
  if (!line.empty()) line[0] = char(std::tolower(static_cast<unsigned char>(line[0])));
  if (line.size() > 200) line = line.substr(0, 197) + "...";
  return line.empty() ? "unknown error" : line;
}

std::string formatBytes(std::uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " bytes";
  static constexpr const char* kUnits[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double v = double(bytes);
  int u = -1;
  while (v >= 1024.0 && u < 5) {
    v /= 1024.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %s", v, kUnits[u]);
  return buf;
}

std::uint64_t fileSize(const std::filesystem::path& path) {
  std::error_code ec;
  std::uint64_t size = std::filesystem::file_size(path, ec);
  return ec ? 0 : size;
}

std::string readPrefix(const std::filesystem::path& path, std::size_t limit) {
  std::ifstream in(path, std::ios::binary);
  std::string text(limit, '\0');
  in.read(text.data(), std::streamsize(limit));
  text.resize(std::size_t(std::max<std::streamsize>(in.gcount(), 0)));
  return text;
}

bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
    bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
    if (da && db) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      std::string na = a.substr(i, i2 - i), nb = b.substr(j, j2 - j);
      na.erase(0, std::min(na.find_first_not_of('0'), na.size()));
      nb.erase(0, std::min(nb.find_first_not_of('0'), nb.size()));
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = i2;
      j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return a.size() - i < b.size() - j;
  return a < b;  // equal up to leading zeros: any fixed order
}

Result<std::uint64_t> checkedProduct(const std::string& where, std::uint64_t a, std::uint64_t b,
                                     std::uint64_t c, std::uint64_t d) {
  std::uint64_t r = 0;
  if (__builtin_mul_overflow(a, b, &r) || __builtin_mul_overflow(r, c, &r) ||
      __builtin_mul_overflow(r, d, &r))
    return badInput(where, "declared volume size overflows 64 bits (" + std::to_string(a) + "x" +
                               std::to_string(b) + "x" + std::to_string(c) + ")");
  return r;
}

namespace {

std::string vecText(glm::dvec3 v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", v.x, v.y, v.z);
  return buf;
}

bool finite(glm::dvec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

Result<void> checkGeometry(const std::string& where, const std::array<std::uint64_t, 3>& dims,
                           glm::dvec3 spacing, glm::dvec3 origin, const glm::dmat3& direction) {
  for (std::uint64_t d : dims) {
    if (d == 0)
      return badInput(where, "zero dimension in size " + std::to_string(dims[0]) + "x" +
                                 std::to_string(dims[1]) + "x" + std::to_string(dims[2]));
    if (d > std::uint64_t(std::numeric_limits<int>::max()))
      return badInput(where, "dimension " + std::to_string(d) + " is too large (at most " +
                                 std::to_string(std::numeric_limits<int>::max()) + " per axis)");
  }
  if (!finite(spacing) || spacing.x <= 0 || spacing.y <= 0 || spacing.z <= 0)
    return badInput(where, "invalid spacing " + vecText(spacing) + ": must be finite and positive");
  if (!finite(origin)) return badInput(where, "invalid origin " + vecText(origin) + ": not finite");
  for (int c = 0; c < 3; ++c)
    if (!finite(direction[c])) return badInput(where, "invalid direction matrix: not finite");
  // Columns are unit vectors in every format we read, so |det| measures how
  // close to degenerate the axes are; 1e-6 is far below any real scan's skew.
  if (!(std::abs(glm::determinant(direction)) > 1e-6))
    return badInput(where, "invalid direction matrix: singular (axes are parallel or zero)");
  return {};
}

std::uint64_t memoryBudget(const VolumeLoadOptions& options) {
  return options.maxMemoryBytes ? options.maxMemoryBytes : defaultMemoryBudget();
}

double childSeconds(const VolumeLoadOptions& options, std::uint64_t inputBytes) {
  return options.readerSeconds > 0 ? options.readerSeconds : detail::childReadSeconds(inputBytes);
}

Result<void> checkBudget(const std::string& where, std::uint64_t needed,
                         const VolumeLoadOptions& options) {
  const std::uint64_t budget = memoryBudget(options);
  if (needed > budget)
    return badInput(where, "volume needs " + formatBytes(needed) +
                               ", more than the memory budget of " + formatBytes(budget) +
                               " (--max-memory)");
  return {};
}

Result<void> checkUncompressed(const std::string& where, std::uint64_t declared,
                               std::uint64_t available) {
  if (available < declared)
    return badInput(where, "truncated: header declares " + std::to_string(declared) +
                               " bytes of voxel data, file holds " + std::to_string(available));
  return {};
}

Result<void> checkCompressed(const std::string& where, std::uint64_t declared,
                             std::uint64_t compressedBytes) {
  if (double(declared) > kMaxCompressionRatio * double(compressedBytes))
    return badInput(where, "header declares " + formatBytes(declared) + " of voxel data but the " +
                               "compressed data has only " + formatBytes(compressedBytes) +
                               " (more than " + std::to_string(int(kMaxCompressionRatio)) +
                               ":1 is impossible; damaged or hostile file)");
  return {};
}

namespace {

VoxelType voxelTypeFor(itk::IOComponentEnum c) {
  using C = itk::IOComponentEnum;
  switch (c) {
    case C::UCHAR:
      return VoxelType::U8;
    case C::CHAR:  // int8 widens losslessly
    case C::SHORT:
      return VoxelType::I16;
    case C::USHORT:
      return VoxelType::U16;
    default:
      return VoxelType::F32;  // wider integers and doubles: converted
  }
}

template <class D, class S>
void convertTyped(const S* src, std::size_t n, std::byte* dst) {
  D* out = reinterpret_cast<D*>(dst);
  for (std::size_t i = 0; i < n; ++i) {
    if constexpr (std::is_floating_point_v<D>) {
      out[i] = D(src[i]);
    } else {
      double v = double(src[i]);
      if (std::isnan(v)) v = 0.0;
      v = std::clamp(std::round(v), double(std::numeric_limits<D>::min()),
                     double(std::numeric_limits<D>::max()));
      out[i] = D(v);
    }
  }
}

template <class S>
void convertFrom(const S* src, std::size_t n, VoxelType to, std::byte* dst) {
  switch (to) {
    case VoxelType::U8:
      convertTyped<std::uint8_t>(src, n, dst);
      break;
    case VoxelType::I16:
      convertTyped<std::int16_t>(src, n, dst);
      break;
    case VoxelType::U16:
      convertTyped<std::uint16_t>(src, n, dst);
      break;
    case VoxelType::F32:
      convertTyped<float>(src, n, dst);
      break;
  }
}

}  // namespace

bool isNativeType(itk::IOComponentEnum c, VoxelType t) {
  using C = itk::IOComponentEnum;
  return (c == C::UCHAR && t == VoxelType::U8) || (c == C::SHORT && t == VoxelType::I16) ||
         (c == C::USHORT && t == VoxelType::U16) || (c == C::FLOAT && t == VoxelType::F32);
}

void convertVoxels(const void* src, itk::IOComponentEnum from, std::size_t n, VoxelType to,
                   std::byte* dst) {
  using C = itk::IOComponentEnum;
  switch (from) {
    case C::UCHAR:
      convertFrom(static_cast<const std::uint8_t*>(src), n, to, dst);
      break;
    case C::CHAR:
      convertFrom(static_cast<const std::int8_t*>(src), n, to, dst);
      break;
    case C::USHORT:
      convertFrom(static_cast<const std::uint16_t*>(src), n, to, dst);
      break;
    case C::SHORT:
      convertFrom(static_cast<const std::int16_t*>(src), n, to, dst);
      break;
    case C::UINT:
      convertFrom(static_cast<const unsigned int*>(src), n, to, dst);
      break;
    case C::INT:
      convertFrom(static_cast<const int*>(src), n, to, dst);
      break;
    case C::ULONG:
      convertFrom(static_cast<const unsigned long*>(src), n, to, dst);
      break;
    case C::LONG:
      convertFrom(static_cast<const long*>(src), n, to, dst);
      break;
    case C::ULONGLONG:
      convertFrom(static_cast<const unsigned long long*>(src), n, to, dst);
      break;
    case C::LONGLONG:
      convertFrom(static_cast<const long long*>(src), n, to, dst);
      break;
    case C::FLOAT:
      convertFrom(static_cast<const float*>(src), n, to, dst);
      break;
    case C::DOUBLE:
      convertFrom(static_cast<const double*>(src), n, to, dst);
      break;
    case C::LDOUBLE:
      convertFrom(static_cast<const long double*>(src), n, to, dst);
      break;
    default:
      CHECK_MSG(false, "convertVoxels: unknown component type");
  }
}

Result<ImageInfo> describeImage(const itk::ImageIOBase& io, const std::string& where) {
  ImageInfo info;
  unsigned ncomp = io.GetNumberOfComponents();
  if (ncomp != 1 || io.GetPixelType() != itk::IOPixelEnum::SCALAR)
    return Error{ErrorCode::Unsupported, where,
                 std::to_string(ncomp) + " components per voxel (" +
                     itk::ImageIOBase::GetPixelTypeAsString(io.GetPixelType()) +
                     "); only scalar volumes are supported"};
  unsigned ndim = io.GetNumberOfDimensions();
  if (ndim == 0) return badInput(where, "image has no dimensions");
  for (unsigned i = 3; i < ndim; ++i) {
    if (io.GetDimensions(i) != 1)
      return Error{ErrorCode::Unsupported, where,
                   std::to_string(ndim) + "-d image (axis " + std::to_string(i + 1) + " has " +
                       std::to_string(io.GetDimensions(i)) +
                       " samples); only 3-d volumes are supported"};
  }
  unsigned n = std::min(ndim, 3u);
  for (unsigned i = 0; i < n; ++i) {
    info.dims[i] = io.GetDimensions(i);
    info.spacing[int(i)] = io.GetSpacing(i);
    info.origin[int(i)] = io.GetOrigin(i);
    std::vector<double> axis = io.GetDirection(i);
    glm::dvec3 col(0.0);
    for (std::size_t j = 0; j < std::min<std::size_t>(axis.size(), 3); ++j) col[int(j)] = axis[j];
    info.direction[int(i)] = col;
  }
  // A 2-D image becomes one slice: its normal completes the frame so that a
  // slice lying in any plane keeps a non-singular direction.
  if (n == 2) {
    glm::dvec3 normal = glm::cross(info.direction[0], info.direction[1]);
    double len = glm::length(normal);
    info.direction[2] = len > 0 ? normal / len : glm::dvec3(0, 0, 1);
  } else if (n == 1) {
    info.direction = glm::dmat3(1.0);
  }
  TV_TRY(checkGeometry(where, info.dims, info.spacing, info.origin, info.direction));

  info.component = io.GetComponentType();
  if (info.component == itk::IOComponentEnum::UNKNOWNCOMPONENTTYPE)
    return Error{ErrorCode::Unsupported, where, "unknown voxel type"};
  info.componentBytes = io.GetComponentSize();
  info.type = voxelTypeFor(info.component);
  info.needsConversion = !isNativeType(info.component, info.type);
  TV_TRY(checkedProduct(where, info.dims[0], info.dims[1], info.dims[2], 1));
  info.voxels = info.dims[0] * info.dims[1] * info.dims[2];
  auto bytes = checkedProduct(where, info.voxels, info.componentBytes, 1, 1);
  if (!bytes.ok()) return bytes.error();
  info.fileBytes = *bytes;
  return info;
}

void readInto(itk::ImageIOBase& io, const ImageInfo& info, std::byte* dst) {
  unsigned ndim = io.GetNumberOfDimensions();
  // ImageFileReader normally sets the region; IOs that stream (MetaImage,
  // NRRD) read exactly this region.
  itk::ImageIORegion region(ndim);
  for (unsigned i = 0; i < ndim; ++i) {
    region.SetIndex(i, 0);
    region.SetSize(i, io.GetDimensions(i));
  }
  io.SetIORegion(region);
  if (!info.needsConversion) {
    io.Read(dst);
    return;
  }
  std::vector<std::byte> staging(info.fileBytes);
  io.Read(staging.data());
  convertVoxels(staging.data(), info.component, info.voxels, info.type, dst);
}

}  // namespace volio
}  // namespace thinvol
