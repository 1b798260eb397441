// The pages of a TIFF stack; see TiffPage.hpp.
#include "TiffPage.hpp"

#include <algorithm>
#include <cctype>
#include <cstdarg>
#include <cstdio>
#include <limits>

#include "VolumeIOInternal.hpp"

namespace thinvol::source::tiffpage {

namespace {

void keepFirst(const Handle& h, std::string& slot, const char* fmt, va_list ap) {
  if (!slot.empty()) return;
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  std::string e = buf;
  // Many messages start with the file name, which the error names already.
  if (e.rfind(h.path + ": ", 0) == 0) e.erase(0, h.path.size() + 2);
  if (e.size() > 200) e = e.substr(0, 197) + "...";
  for (char& c : e)
    if (std::iscntrl(static_cast<unsigned char>(c))) c = ' ';
  // "Read error on strip 3" -> "read error ...", but keep "TIFF" and "IFD".
  if (e.size() > 1 && std::islower(static_cast<unsigned char>(e[1])))
    e[0] = char(std::tolower(static_cast<unsigned char>(e[0])));
  while (!e.empty() && (e.back() == '.' || e.back() == ' ')) e.pop_back();
  slot = e.empty() ? std::string("libtiff error") : e;
}

template <std::string Handle::*kSlot>
int onTiffMessage(TIFF*, void* user, const char*, const char* fmt, va_list ap) {
  auto* h = static_cast<Handle*>(user);
  keepFirst(*h, h->*kSlot, fmt, ap);
  return 1;  // handled: libtiff prints nothing
}

}  // namespace

Result<std::unique_ptr<Handle>> openHandle(const std::string& path, std::uint32_t file,
                                           std::uint64_t maxAlloc) {
  auto h = std::make_unique<Handle>();
  h->file = file;
  h->path = path;
  TIFFOpenOptions* opts = TIFFOpenOptionsAlloc();
  if (!opts) return Error{ErrorCode::Internal, path, "out of memory opening a TIFF file"};
  TIFFOpenOptionsSetErrorHandlerExtR(opts, &onTiffMessage<&Handle::error>, h.get());
  TIFFOpenOptionsSetWarningHandlerExtR(opts, &onTiffMessage<&Handle::warning>, h.get());
  TIFFOpenOptionsSetMaxSingleMemAlloc(opts, tmsize_t(maxAlloc));
  // m: read(), not mmap: a file truncated while open gives an error, not SIGBUS.
  // O: strip and tile offsets are read on demand, not whole arrays per page.
  h->tif = TIFFOpenExt(path.c_str(), "rmO", opts);
  TIFFOpenOptionsFree(opts);
  if (!h->tif) return badInput(path, "not a readable TIFF file: " + h->reason("unknown error"));
  return h;
}

namespace {

Error unsupported(const std::string& what) {
  return Error{ErrorCode::Unsupported, {}, what};
}

Result<VoxelType> voxelTypeOf(std::uint16_t bits, std::uint16_t format) {
  if (bits == 8 && format == SAMPLEFORMAT_UINT) return VoxelType::U8;
  if (bits == 16 && format == SAMPLEFORMAT_UINT) return VoxelType::U16;
  if (bits == 16 && format == SAMPLEFORMAT_INT) return VoxelType::I16;
  if (bits == 32 && format == SAMPLEFORMAT_IEEEFP) return VoxelType::F32;
  static const char* kKinds[] = {"odd-format", "unsigned", "signed", "float"};
  const char* kind = kKinds[format <= SAMPLEFORMAT_IEEEFP ? format : 0];
  return unsupported(std::to_string(bits) + "-bit " + kind +
                     " samples; only uint8, uint16, int16 and float32 are supported");
}

}  // namespace

Result<PageInfo> describePage(TIFF* tif, std::uint64_t maxChunkBytes, bool bottomUp) {
  PageInfo p;
  std::uint32_t subfile = 0;
  if (TIFFGetField(tif, TIFFTAG_SUBFILETYPE, &subfile) &&
      (subfile & (FILETYPE_REDUCEDIMAGE | FILETYPE_MASK))) {
    p.skip = true;
    return p;
  }
  std::uint32_t w = 0, h = 0, depth = 1;
  if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w) || !TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h) ||
      w == 0 || h == 0)
    return badInput({}, "image has no width or height");
  constexpr auto kMaxInt = std::uint32_t(std::numeric_limits<int>::max());
  if (w > kMaxInt || h > kMaxInt)
    return badInput({}, "image size " + std::to_string(w) + "x" + std::to_string(h) +
                            " is too large (at most " + std::to_string(kMaxInt) + " per axis)");
  if (TIFFGetField(tif, TIFFTAG_IMAGEDEPTH, &depth) && depth > 1)
    return unsupported("3-d TIFF image (image depth " + std::to_string(depth) + ")");
  std::uint16_t spp = 1, bits = 1, format = SAMPLEFORMAT_UINT, photometric = 0,
                compression = COMPRESSION_NONE;
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
  if (spp != 1)
    return unsupported(std::to_string(spp) +
                       " samples per pixel; only single-channel slices are supported");
  TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
  auto type = voxelTypeOf(bits, format);
  if (!type.ok()) return type.error();
  p.type = *type;
  if (!TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric) ||
      (photometric != PHOTOMETRIC_MINISBLACK && photometric != PHOTOMETRIC_MINISWHITE))
    return unsupported("photometric interpretation " + std::to_string(photometric) +
                       "; only greyscale slices are supported");
  TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &compression);
  if (!TIFFIsCODECConfigured(compression))
    return unsupported("compression " + std::to_string(compression) + " is not available");
  p.width = w;
  p.height = h;
  p.layout.bottomUp = bottomUp;
  p.layout.tiled = TIFFIsTiled(tif) != 0;
  std::uint64_t blockBytes = 0, libtiffBytes = 0;
  if (p.layout.tiled) {
    if (!TIFFGetField(tif, TIFFTAG_TILEWIDTH, &p.layout.blockW) ||
        !TIFFGetField(tif, TIFFTAG_TILELENGTH, &p.layout.blockH) || p.layout.blockW == 0 ||
        p.layout.blockH == 0 || p.layout.blockW > kMaxInt || p.layout.blockH > kMaxInt)
      return badInput({}, "invalid tile size");
    libtiffBytes = TIFFTileSize64(tif);
  } else {
    std::uint32_t rows = 0;
    TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &rows);
    p.layout.blockW = w;
    p.layout.blockH = std::clamp<std::uint32_t>(rows, 1, h);
    libtiffBytes = TIFFStripSize64(tif);
  }
  auto bytes =
      volio::checkedProduct({}, p.layout.blockW, p.layout.blockH, bytesPerVoxel(p.type), 1);
  if (!bytes.ok()) return bytes.error();
  blockBytes = *bytes;
  if (blockBytes != libtiffBytes)
    return badInput({}, "inconsistent " + std::string(p.layout.tiled ? "tile" : "strip") +
                            " size (" + std::to_string(libtiffBytes) + " bytes, expected " +
                            std::to_string(blockBytes) + ")");
  if (blockBytes > maxChunkBytes)
    return badInput({}, std::string(p.layout.tiled ? "a tile" : "a strip") + " holds " +
                            volio::formatBytes(blockBytes) + ", more than the chunk limit of " +
                            volio::formatBytes(maxChunkBytes));
  return p;
}

}  // namespace thinvol::source::tiffpage
