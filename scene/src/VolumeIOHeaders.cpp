// Text and binary headers read by us before ITK sees a file: the helpers the
// size checks of VolumeIO.cpp use, and the guards that refuse a NIfTI or
// MetaImage header ITK's readers would abort, hang or overflow on (see
// VolumeIOInternal.hpp).
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "TextNumbers.hpp"
#include "VolumeIOInternal.hpp"

namespace thinvol::volio {

using detail::wholeNumber;

bool isGzip(const std::filesystem::path& path) {
  std::string head = readPrefix(path, 2);
  return head.size() == 2 && static_cast<unsigned char>(head[0]) == 0x1f &&
         static_cast<unsigned char>(head[1]) == 0x8b;
}

std::string trim(std::string_view s) {
  std::size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string_view::npos) return {};
  std::size_t b = s.find_last_not_of(" \t\r");
  return std::string(s.substr(a, b - a + 1));
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}


// Splits text into "key<sep>value" lines up to the first empty line (NRRD's
// end of header) or the end of text. This is a size check on top of ITK's
// parser, not a parser: it only looks at the fields that say where the voxel
// data is and how it is encoded.
// MetaImage has no blank line: its header ends with the stopKey line
// (ElementDataFile), after which binary data could look like anything.
std::vector<HeaderLine> headerLines(const std::string& text, char sep, std::size_t* headerEnd,
                                    std::string_view stopKey) {
  std::vector<HeaderLine> lines;
  *headerEnd = std::string::npos;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    std::size_t next = nl == std::string::npos ? text.size() : nl + 1;
    std::string line = trim(
        std::string_view(text).substr(pos, (nl == std::string::npos ? text.size() : nl) - pos));
    if (line.empty() && nl != std::string::npos) {
      *headerEnd = next;
      break;
    }
    std::size_t at = line.find(sep);
    // NRRD key/value pairs ("key:=value") and comments say nothing about data.
    if (at != std::string::npos && line[0] != '#' && line.find(":=") == std::string::npos) {
      lines.push_back({lower(trim(line.substr(0, at))), trim(line.substr(at + 1)), next});
      if (!stopKey.empty() && lines.back().key == stopKey) {
        *headerEnd = next;
        break;
      }
    }
    pos = next;
  }
  return lines;
}

const HeaderLine* findField(const std::vector<HeaderLine>& lines,
                            std::initializer_list<std::string_view> keys) {
  for (const HeaderLine& l : lines)
    for (auto k : keys)
      if (l.key == k) return &l;
  return nullptr;
}

std::filesystem::path besideHeader(const std::filesystem::path& header, const std::string& name) {
  std::filesystem::path p(name);
  return p.is_absolute() ? p : header.parent_path() / p;
}

std::string niftiHeaderBytes(const std::filesystem::path& path) {
  std::string name = path.filename().string();
  for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
  std::filesystem::path header = path;
  const std::size_t img = name.rfind(".img");
  if (img != std::string::npos && (img + 4 == name.size() || name.substr(img) == ".img.gz")) {
    const std::string stem = path.filename().string().substr(0, img);
    header = path.parent_path() / (stem + ".hdr");
    std::error_code ec;
    if (!std::filesystem::exists(header, ec)) header += ".gz";
  }
  // gzread reads a file that is not gzip-compressed as it is.
  std::string h;
  if (gzFile gz = gzopen(header.c_str(), "rb")) {
    h.resize(540);
    const int n = gzread(gz, h.data(), unsigned(h.size()));
    h.resize(n > 0 ? std::size_t(n) : 0);
    gzclose(gz);
  }
  return h;
}

namespace {

// Little reads at byte offsets, in the header's byte order.
struct Fields {
  const std::string& h;
  bool swap;
  template <class T>
  T at(std::size_t offset) const {
    unsigned char b[sizeof(T)];
    std::memcpy(b, h.data() + offset, sizeof(T));
    if (swap) std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
};

std::int32_t swapped(std::int32_t v) {
  unsigned char b[4];
  std::memcpy(b, &v, 4);
  std::reverse(b, b + 4);
  std::memcpy(&v, b, 4);
  return v;
}

}  // namespace

namespace {

Error notNifti(const std::string& where, const std::string& what) {
  return badInput(where, "not a readable NIfTI file: " + what);
}

Error notMeta(const std::string& where, const std::string& what) {
  return badInput(where, "not a readable MetaImage file: " + what);
}

}  // namespace

Result<NiftiLayout> guardNiftiHeader(const std::string& where, const std::string& h) {
  if (h.size() < 348)
    return notNifti(where, "truncated NIfTI header: " + std::to_string(h.size()) +
                               " of 348 bytes");
  std::int32_t size = 0;
  std::memcpy(&size, h.data(), 4);
  const bool swap = size != 348 && size != 540;
  if (swap) size = swapped(size);
  if (size != 348 && size != 540)
    return notNifti(where, "not a NIfTI-1 or NIfTI-2 header (sizeof_hdr " + std::to_string(size) +
                               ")");
  const bool two = size == 540;
  if (two && h.size() < 540)
    return notNifti(where, "truncated NIfTI-2 header: " + std::to_string(h.size()) +
                               " of 540 bytes");
  const Fields f{h, swap};
  std::int64_t dim[8];
  double pixdim[8], quat[6], srow[12];
  double voxOffset;
  int qformCode, sformCode;
  std::int64_t bitpix;
  if (two) {
    bitpix = f.at<std::int16_t>(14);
    for (int i = 0; i < 8; ++i) dim[i] = f.at<std::int64_t>(16 + 8 * i);
    for (int i = 0; i < 8; ++i) pixdim[i] = f.at<double>(104 + 8 * i);
    voxOffset = double(f.at<std::int64_t>(168));
    qformCode = f.at<std::int32_t>(344);
    sformCode = f.at<std::int32_t>(348);
    for (int i = 0; i < 6; ++i) quat[i] = f.at<double>(352 + 8 * i);
    for (int i = 0; i < 12; ++i) srow[i] = f.at<double>(400 + 8 * i);
  } else {
    bitpix = f.at<std::int16_t>(72);
    for (int i = 0; i < 8; ++i) dim[i] = f.at<std::int16_t>(40 + 2 * i);
    for (int i = 0; i < 8; ++i) pixdim[i] = f.at<float>(76 + 4 * i);
    voxOffset = f.at<float>(108);
    qformCode = f.at<std::int16_t>(252);
    sformCode = f.at<std::int16_t>(254);
    for (int i = 0; i < 6; ++i) quat[i] = f.at<float>(256 + 4 * i);
    for (int i = 0; i < 12; ++i) srow[i] = f.at<float>(280 + 4 * i);
  }
  if (dim[0] < 1 || dim[0] > 7)
    return notNifti(where, "dim[0] = " + std::to_string(dim[0]) + ": must be 1 to 7 dimensions");
  for (int i = 1; i <= dim[0]; ++i)
    if (dim[i] < 1 || dim[i] > std::numeric_limits<std::int32_t>::max())
      return notNifti(where, "dim[" + std::to_string(i) + "] = " + std::to_string(dim[i]) +
                                 ": must be 1 to 2147483647");
  for (int i = 0; i <= std::min<std::int64_t>(dim[0], 3); ++i)
    if (!std::isfinite(pixdim[i]))
      return notNifti(where, "pixdim[" + std::to_string(i) + "] is not finite");
  // No file is 2^50 bytes long; the bound keeps the offset's conversion
  // to an integer defined.
  if (!(voxOffset >= 0.0 && voxOffset <= 0x1p50))
    return notNifti(where, "vox_offset is not a number of bytes from 0 to 2^50");
  if (qformCode > 0)
    for (double q : quat)
      if (!std::isfinite(q))
        return notNifti(where, "the qform (quatern_b..d, qoffset_x..z) is not finite");
  if (sformCode > 0) {
    for (double s : srow)
      if (!std::isfinite(s)) return notNifti(where, "the sform (srow_x..z) is not finite");
    const glm::dmat3 m(srow[0], srow[4], srow[8], srow[1], srow[5], srow[9], srow[2], srow[6],
                       srow[10]);
    const double scale = glm::length(m[0]) * glm::length(m[1]) * glm::length(m[2]);
    if (!(std::abs(glm::determinant(m)) > 1e-12 * scale))
      return notNifti(where, "the sform (srow_x..z) is singular (axes parallel or zero)");
  }
  NiftiLayout layout;
  if (bitpix > 0 && bitpix % 8 == 0) layout.bytesPerVoxel = std::uint64_t(bitpix / 8);
  layout.voxOffset = voxOffset;
  return layout;
}

Result<std::vector<std::filesystem::path>> guardMetaHeader(const std::filesystem::path& path,
                                                           const std::string& where) {
  const std::string text = readPrefix(path, kHeaderScanLimit);
  std::size_t end = std::string::npos;
  const std::vector<HeaderLine> lines = headerLines(text, '=', &end, "elementdatafile");
  const HeaderLine* dataFile = findField(lines, {"elementdatafile"});
  if (!dataFile)
    return notMeta(where, text.size() >= kHeaderScanLimit
                               ? "the header does not end (no ElementDataFile) within 1 MiB"
                               : "the header has no ElementDataFile line");
  // MetaIO reads the header as C strings: a NUL hides the rest of a line
  // from it (and from no check here), a control byte is no text header.
  for (std::size_t i = 0; i < std::min(end, text.size()); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 && c != '\n' && c != '\r' && c != '\t')
      return notMeta(where, "the header holds a control byte (" + std::to_string(int(c)) +
                                ") at byte " + std::to_string(i));
  }
  // MetaIO matches keys case-sensitively: a line it would not take for one
  // of these (e.g. "ElementDaTaFile") must not be taken for it here either
  // (found by fuzz_volume_file: MetaIO read on to a later pattern line and
  // divided by zero).
  {
    static const char* const kKeys[] = {"NDims",           "DimSize",        "ElementType",
                                        "ElementNumberOfChannels", "ElementDataFile",
                                        "CompressedData",  "CompressedDataSize"};
    int seen[std::size(kKeys)] = {};
    std::size_t pos = 0;
    while (pos < std::min(end, text.size())) {
      std::size_t nl = text.find('\n', pos);
      if (nl == std::string::npos) nl = text.size();
      const std::string line = trim(std::string_view(text).substr(pos, nl - pos));
      pos = nl + 1;
      const std::size_t eq = line.find('=');
      if (eq == std::string::npos) continue;
      const std::string k = trim(std::string_view(line).substr(0, eq));
      const std::string lk = lower(k);
      for (std::size_t i = 0; i < std::size(kKeys); ++i) {
        if (lk != lower(kKeys[i])) continue;
        if (k != kKeys[i])
          return notMeta(where, "the key '" + k + "' must be spelled " + kKeys[i]);
        // MetaIO takes the last of a repeated key, the checks here the
        // first (found by fuzz_volume_file: a second "NDims =
        // 399999999999" hung it).
        if (++seen[i] > 1) return notMeta(where, std::string(kKeys[i]) + " is given twice");
      }
    }
  }
  // MetaIO keeps the data file's name in a fixed buffer.
  if (dataFile->value.size() > 254)
    return notMeta(where, "ElementDataFile is longer than 254 characters");
  const HeaderLine* ndimsLine = findField(lines, {"ndims"});
  std::uint64_t ndims = 0;
  if (!ndimsLine || !wholeNumber(ndimsLine->value, 16, ndims) || ndims < 1)
    return notMeta(where, ndimsLine ? "NDims = " + ndimsLine->value + ": must be 1 to 16"
                                     : std::string("the header has no NDims line"));
  const HeaderLine* dimLine = findField(lines, {"dimsize"});
  if (!dimLine) return notMeta(where, "the header has no DimSize line");
  const std::vector<std::string> dims = words(dimLine->value);
  if (dims.size() != ndims)
    return notMeta(where, "DimSize has " + std::to_string(dims.size()) + " numbers, NDims is " +
                               std::to_string(ndims));
  std::uint64_t voxels = 1, last = 1;
  for (const std::string& d : dims) {
    if (!wholeNumber(d, std::uint64_t(std::numeric_limits<std::int32_t>::max()), last) ||
        last < 1)
      return notMeta(where, "DimSize " + d + ": every size must be 1 to 2147483647");
    voxels = voxels > (std::uint64_t(1) << 62) / last ? std::uint64_t(1) << 62 : voxels * last;
  }
  static const std::set<std::string> types = {
      "met_char",  "met_uchar",     "met_short",      "met_ushort", "met_int",   "met_uint",
      "met_long",  "met_ulong",     "met_long_long",  "met_ulong_long", "met_float", "met_double"};
  const HeaderLine* type = findField(lines, {"elementtype"});
  if (!type) return notMeta(where, "the header has no ElementType line");
  if (!types.count(lower(type->value)))
    return notMeta(where, "ElementType " + type->value + " is not a scalar MET_ type");
  if (const HeaderLine* ch = findField(lines, {"elementnumberofchannels"})) {
    std::uint64_t n = 0;
    if (!wholeNumber(ch->value, 65536, n) || n < 1)
      return notMeta(where, "ElementNumberOfChannels = " + ch->value + ": must be 1 to 65536");
  }
  const std::vector<std::string> data = words(dataFile->value);
  if (data.empty()) return notMeta(where, "ElementDataFile names no data");
  // LOCAL alone: MetaIO takes "LOCAL %03d 8 2 ..." for a slice pattern
  // (and divides by its step: a division by zero, found by fuzz_volume_file).
  if (lower(data[0]) == "local") {
    if (data.size() != 1) return notMeta(where, "ElementDataFile LOCAL takes nothing after it");
    return std::vector<std::filesystem::path>{};
  }
  // A LIST names at most one file per voxel, a pattern at most the last
  // axis' slices; the names of a LIST follow the header.
  const DataFileField field{path, where, "not a readable MetaImage file: ", "ElementDataFile",
                            dataFile->value, text, end, text.size(),
                            data[0] == "LIST" ? voxels : last};
  return namedDataFiles(field);
}

}  // namespace thinvol::volio
