// The NRRD and MetaImage header parser of MappedRawSource; see
// MappedRawHeader.hpp.
#include "MappedRawHeader.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <vector>

#include "VolumeIOInternal.hpp"

namespace thinvol::source {

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = char(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

bool isNrrdName(const std::string& lowerName) {
  return lowerName.ends_with(".nrrd") || lowerName.ends_with(".nhdr");
}
bool isMetaName(const std::string& lowerName) {
  return lowerName.ends_with(".mha") || lowerName.ends_with(".mhd");
}

namespace {

using volio::readPrefix;

std::string_view trim(std::string_view s) {
  std::size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string_view::npos) return {};
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    std::size_t a = s.find_first_not_of(" \t\r", i);
    if (a == std::string_view::npos) break;
    std::size_t b = std::min(s.find_first_of(" \t\r", a), s.size());
    out.push_back(s.substr(a, b - a));
    i = b;
  }
  return out;
}

template <class T>
bool parseNumber(std::string_view s, T& out) {
  s = trim(s);
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && !s.empty();
}

// Exactly n numbers separated by blanks (MetaImage) or n entries of a list.
template <class T>
bool parseList(std::string_view s, std::size_t n, std::vector<T>& out) {
  std::vector<std::string_view> w = words(s);
  if (w.size() != n) return false;
  out.assign(n, T{});
  for (std::size_t i = 0; i < n; ++i)
    if (!parseNumber(w[i], out[i])) return false;
  return true;
}

// An NRRD vector "(1,0,0)" with n components.
bool parseVector(std::string_view s, std::size_t n, glm::dvec3& out) {
  s = trim(s);
  if (s.size() < 2 || s.front() != '(' || s.back() != ')') return false;
  s = s.substr(1, s.size() - 2);
  out = glm::dvec3(0.0);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t comma = s.find(',');
    if ((comma == std::string_view::npos) != (i + 1 == n)) return false;
    if (!parseNumber(s.substr(0, comma), out[int(i)])) return false;
    s = comma == std::string_view::npos ? std::string_view() : s.substr(comma + 1);
  }
  return true;
}

Error unsupported(const std::string& where, const std::string& what) {
  return Error{ErrorCode::Unsupported, where, what};
}

// The fields of a text header, keyed as the format spells them, each once.
struct HeaderFields {
  std::map<std::string, std::string, std::less<>> values;
  std::size_t end = std::string::npos;  // offset just past the header
  bool terminated = false;              // ended by its blank line (NRRD) or ElementDataFile line
  const std::string* get(std::string_view key) const {
    auto it = values.find(key);
    return it == values.end() ? nullptr : &it->second;
  }
};

// One "key<sep>value" per line; NRRD ends at a blank line, MetaImage after the
// ElementDataFile line (binary data follows it). truncated: text is a prefix.
Result<HeaderFields> splitHeader(const std::string& where, const std::string& text, bool nrrd,
                                 bool truncated) {
  HeaderFields h;
  std::size_t pos = 0;
  int lineNo = 0;
  if (nrrd) {  // the magic line, "NRRD0004"
    pos = std::min(text.find('\n'), text.size());
    if (pos < 8 || text.compare(0, 7, "NRRD000") != 0)
      return badInput(where, "not a NRRD file (no NRRD000x magic line)");
    ++pos;
    ++lineNo;
  }
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos && truncated) break;  // the line may go on
    std::size_t next = nl == std::string::npos ? text.size() : nl + 1;
    std::string_view line =
        trim(std::string_view(text).substr(pos, std::min(nl, text.size()) - pos));
    ++lineNo;
    pos = next;
    if (line.empty()) {
      if (nrrd && nl != std::string::npos) {
        h.end = next;
        h.terminated = true;
        return h;
      }
      continue;
    }
    if (nrrd && line[0] == '#') continue;
    std::size_t at = line.find(nrrd ? ':' : '=');
    if (at == std::string_view::npos || at == 0)
      return badInput(where, "header line " + std::to_string(lineNo) + " is not '" +
                                 (nrrd ? "field: value" : "key = value") + "'");
    if (nrrd && at + 1 < line.size() && line[at + 1] == '=') continue;  // key:=value pair
    std::string key = std::string(trim(line.substr(0, at)));
    if (nrrd) key = lower(key);
    std::string value(trim(line.substr(at + 1)));
    if (key.size() > 64)
      return badInput(where,
                      "header line " + std::to_string(lineNo) + " has an overlong field name");
    if (!h.values.emplace(key, value).second)
      return badInput(where, "header field '" + key + "' appears twice");
    // NRRD's "data file: LIST" is followed by file names, not fields.
    bool list = nrrd && (key == "data file" || key == "datafile") && value.rfind("LIST", 0) == 0;
    if (list || (!nrrd && key == "ElementDataFile")) {
      h.end = next;
      h.terminated = true;
      return h;
    }
  }
  if (truncated)
    return badInput(where, std::string("header longer than ") +
                               volio::formatBytes(kMaxHeaderBytes) + " (no end found)");
  if (!nrrd) return badInput(where, "header has no ElementDataFile line");
  h.end = text.size();  // a detached NRRD header without a blank line
  return h;
}

Result<VoxelType> nrrdType(const std::string& where, const std::string& t) {
  std::string s = lower(t);
  if (s == "uchar" || s == "unsigned char" || s == "uint8" || s == "uint8_t") return VoxelType::U8;
  if (s == "short" || s == "short int" || s == "signed short" || s == "signed short int" ||
      s == "int16" || s == "int16_t")
    return VoxelType::I16;
  if (s == "ushort" || s == "unsigned short" || s == "unsigned short int" || s == "uint16" ||
      s == "uint16_t")
    return VoxelType::U16;
  if (s == "float") return VoxelType::F32;
  return unsupported(where, "NRRD type '" + t.substr(0, 40) +
                                "' cannot be mapped; only uint8, int16, uint16 and float are");
}

Result<VoxelType> metaType(const std::string& where, const std::string& t) {
  if (t == "MET_UCHAR") return VoxelType::U8;
  if (t == "MET_SHORT") return VoxelType::I16;
  if (t == "MET_USHORT") return VoxelType::U16;
  if (t == "MET_FLOAT") return VoxelType::F32;
  return unsupported(where, "ElementType '" + t.substr(0, 40) +
                                "' cannot be mapped; only MET_UCHAR, MET_SHORT, MET_USHORT and "
                                "MET_FLOAT are");
}

// A data file name beside the header; patterns and lists are not one file.
Result<std::filesystem::path> dataFileName(const std::string& where,
                                           const std::filesystem::path& header,
                                           const std::string& name) {
  if (name.empty()) return badInput(where, "empty data file name");
  if (name.rfind("LIST", 0) == 0 || name.find('%') != std::string::npos ||
      name.find_first_of(" \t") != std::string::npos)
    return unsupported(where, "data file '" + name.substr(0, 80) +
                                  "' spreads the data over several files; only one is mapped");
  std::filesystem::path p(name);
  return p.is_absolute() ? p : header.parent_path() / p;
}

Result<RawLayout> parseNrrd(const std::filesystem::path& path, const std::string& text,
                            bool truncated) {
  const std::string where = path.string();
  auto split = splitHeader(where, text, true, truncated);
  if (!split.ok()) return split.error();
  const HeaderFields& h = *split;
  RawLayout r;
  auto need = [&](const char* key) -> Result<std::string> {
    if (const std::string* v = h.get(key)) return *v;
    return badInput(where, std::string("NRRD header has no '") + key + "' field");
  };
  auto either = [&](const char* a, const char* b) { return h.get(a) ? h.get(a) : h.get(b); };
  auto enc = need("encoding");
  if (!enc.ok()) return enc.error();
  if (lower(*enc) != "raw")
    return unsupported(where, "NRRD encoding '" + enc->substr(0, 20) + "' is not raw");
  auto dimText = need("dimension");
  if (!dimText.ok()) return dimText.error();
  std::uint64_t dim = 0;
  if (!parseNumber(*dimText, dim) || dim == 0)
    return badInput(where, "invalid NRRD dimension '" + dimText->substr(0, 20) + "'");
  if (dim != 2 && dim != 3)
    return unsupported(where, std::to_string(dim) + "-d NRRD; only 2-d and 3-d images are mapped");
  auto typeText = need("type");
  if (!typeText.ok()) return typeText.error();
  auto type = nrrdType(where, *typeText);
  if (!type.ok()) return type.error();
  r.type = *type;
  auto sizesText = need("sizes");
  if (!sizesText.ok()) return sizesText.error();
  std::vector<std::uint64_t> sizes;
  if (!parseList(*sizesText, dim, sizes))
    return badInput(where, "invalid NRRD sizes '" + sizesText->substr(0, 60) + "'");
  r.dim = std::size_t(dim);
  for (std::size_t i = 0; i < dim; ++i) r.dims[i] = sizes[i];
  if (const std::string* e = h.get("endian")) {
    if (lower(*e) != "little" && lower(*e) != "big")
      return badInput(where, "invalid NRRD endian '" + e->substr(0, 20) + "'");
    r.bigEndian = lower(*e) == "big";
  } else if (bytesPerVoxel(r.type) > 1) {
    return badInput(where, "NRRD header has no 'endian' field for multi-byte voxels");
  }
  if (const std::string* k = h.get("kinds")) {
    std::vector<std::string_view> w = words(*k);
    if (w.size() != dim) return badInput(where, "invalid NRRD kinds '" + k->substr(0, 60) + "'");
    for (std::string_view kind : w) {
      std::string s = lower(kind);
      if (s != "domain" && s != "space" && s != "time" && s != "none" && s != "???")
        return unsupported(
            where, "NRRD axis kind '" + s.substr(0, 20) + "'; only scalar volumes are supported");
    }
  }
  const std::string* skip = either("byte skip", "byteskip");
  if (skip && (!parseNumber(*skip, r.byteSkip) || r.byteSkip < -1))
    return badInput(where, "invalid NRRD byte skip '" + skip->substr(0, 20) + "'");
  const std::string* lines = either("line skip", "lineskip");
  if (lines && !parseNumber(*lines, r.lineSkip))
    return badInput(where, "invalid NRRD line skip '" + lines->substr(0, 20) + "'");

  // Space: LPS is ITK's; RAS and LAS are flipped into it, as ITK does.
  std::size_t spaceDim = 0;
  glm::dvec3 flip(1.0);
  if (const std::string* s = h.get("space")) {
    std::string name = lower(*s);
    if (name == "right-anterior-superior" || name == "ras") flip = glm::dvec3(-1, -1, 1);
    if (name == "left-anterior-superior" || name == "las") flip = glm::dvec3(-1, 1, 1);
    static const std::string kSpaces3 =
        " ras las lps right-anterior-superior left-anterior-superior left-posterior-superior"
        " scanner-xyz 3d-right-handed 3d-left-handed ";
    if (name.find(' ') == std::string::npos && kSpaces3.find(" " + name + " ") != std::string::npos)
      spaceDim = 3;
    if (spaceDim == 0)
      return unsupported(where, "NRRD space '" + s->substr(0, 40) + "' is not a 3-d space");
  }
  if (const std::string* sd = h.get("space dimension")) {
    std::uint64_t n = 0;
    if (!parseNumber(*sd, n) || n == 0 || n > 3 || (spaceDim && n != spaceDim))
      return badInput(where, "invalid NRRD space dimension '" + sd->substr(0, 20) + "'");
    spaceDim = std::size_t(n);
  }
  if (spaceDim && spaceDim != dim)
    return unsupported(where, "NRRD space of dimension " + std::to_string(spaceDim) + " for a " +
                                  std::to_string(dim) + "-d image");
  const std::string* dirs = h.get("space directions");
  if (dirs && !spaceDim) return badInput(where, "NRRD space directions without a space");
  if (dirs) {
    std::vector<std::string_view> w = words(*dirs);
    if (w.size() != dim)
      return badInput(where, "invalid NRRD space directions '" + dirs->substr(0, 80) + "'");
    for (std::size_t i = 0; i < dim; ++i) {
      glm::dvec3 v(0.0);
      if (lower(w[i]) == "none")
        return unsupported(where, "NRRD domain axis " + std::to_string(i) + " has no direction");
      if (!parseVector(w[i], spaceDim, v))
        return badInput(where, "invalid NRRD space directions '" + dirs->substr(0, 80) + "'");
      double len = glm::length(v);
      r.spacing[int(i)] = len;
      r.direction[int(i)] = len > 0 && std::isfinite(len) ? v * flip / len : v;
    }
  } else if (const std::string* sp = h.get("spacings")) {
    std::vector<double> s;
    if (!parseList(*sp, dim, s))
      return badInput(where, "invalid NRRD spacings '" + sp->substr(0, 60) + "'");
    for (std::size_t i = 0; i < dim; ++i) {
      if (spaceDim && !std::isnan(s[i]))
        return badInput(where, "NRRD spacings with a space (use space directions)");
      if (!std::isnan(s[i])) r.spacing[int(i)] = s[i];  // NaN: unknown, ITK keeps 1
    }
  }
  if (const std::string* o = h.get("space origin")) {
    if (!spaceDim) return badInput(where, "NRRD space origin without a space");
    if (!parseVector(*o, spaceDim, r.origin))
      return badInput(where, "invalid NRRD space origin '" + o->substr(0, 60) + "'");
    if (std::isnan(r.origin.x)) r.origin = glm::dvec3(0.0);  // unknown, as ITK has it
    r.origin *= flip;
  }
  if (!spaceDim && (h.get("axis mins") || h.get("axismins")))
    return unsupported(where, "NRRD axis mins without a space are not supported");
  if (const std::string* df = either("data file", "datafile")) {
    auto p = dataFileName(where, path, *df);
    if (!p.ok()) return p.error();
    r.data = *p;
  } else {
    if (!h.terminated)
      return badInput(where, "NRRD header has no blank line before the data and no data file");
    r.data = path;
    r.offset = h.end;
  }
  return r;
}

Result<RawLayout> parseMeta(const std::filesystem::path& path, const std::string& text,
                            bool truncated) {
  const std::string where = path.string();
  auto split = splitHeader(where, text, false, truncated);
  if (!split.ok()) return split.error();
  const HeaderFields& h = *split;
  RawLayout r;
  auto anyOf = [&](std::initializer_list<const char*> keys) -> const std::string* {
    for (const char* k : keys)
      if (const std::string* v = h.get(k)) return v;
    return nullptr;
  };
  auto isTrue = [](const std::string& v) {
    std::string s = lower(v);
    return s == "true" || s == "t" || s == "1";
  };
  if (const std::string* c = h.get("CompressedData"); c && isTrue(*c))
    return unsupported(where, "compressed MetaImage data cannot be mapped");
  if (const std::string* b = h.get("BinaryData"); b && !isTrue(*b))
    return unsupported(where, "ASCII MetaImage data cannot be mapped");
  const std::string* nd = h.get("NDims");
  if (!nd) return badInput(where, "MetaImage header has no NDims");
  std::uint64_t dim = 0;
  if (!parseNumber(*nd, dim) || dim == 0)
    return badInput(where, "invalid NDims '" + nd->substr(0, 20) + "'");
  if (dim != 2 && dim != 3)
    return unsupported(where,
                       "NDims " + std::to_string(dim) + "; only 2-d and 3-d images are mapped");
  if (const std::string* ch = h.get("ElementNumberOfChannels")) {
    std::uint64_t n = 0;
    if (!parseNumber(*ch, n) || n != 1)
      return unsupported(where, "ElementNumberOfChannels " + ch->substr(0, 20) +
                                    "; only scalar volumes are supported");
  }
  const std::string* et = h.get("ElementType");
  if (!et) return badInput(where, "MetaImage header has no ElementType");
  auto type = metaType(where, *et);
  if (!type.ok()) return type.error();
  r.type = *type;
  const std::string* ds = h.get("DimSize");
  std::vector<std::uint64_t> sizes;
  if (!ds || !parseList(*ds, dim, sizes))
    return badInput(where, "missing or invalid DimSize (" + std::to_string(dim) + " sizes)");
  r.dim = std::size_t(dim);
  for (std::size_t i = 0; i < dim; ++i) r.dims[i] = sizes[i];
  std::vector<double> v;
  if (const std::string* s = anyOf({"ElementSpacing", "ElementSize"})) {
    if (!parseList(*s, dim, v)) return badInput(where, "invalid ElementSpacing");
    for (std::size_t i = 0; i < dim; ++i) r.spacing[int(i)] = v[i];
  }
  if (const std::string* o = anyOf({"Offset", "Position", "Origin"})) {
    if (!parseList(*o, dim, v)) return badInput(where, "invalid Offset");
    for (std::size_t i = 0; i < dim; ++i) r.origin[int(i)] = v[i];
  }
  if (const std::string* m = anyOf({"TransformMatrix", "Rotation", "Orientation"})) {
    if (!parseList(*m, dim * dim, v)) return badInput(where, "invalid TransformMatrix");
    // Row i of the matrix is axis i (ITK's MetaImageIO).
    for (std::size_t i = 0; i < dim; ++i)
      for (std::size_t j = 0; j < dim; ++j) r.direction[int(i)][int(j)] = v[i * dim + j];
  }
  if (const std::string* msb = anyOf({"ElementByteOrderMSB", "BinaryDataByteOrderMSB"}))
    r.bigEndian = isTrue(*msb);
  if (const std::string* hs = h.get("HeaderSize"))
    if (!parseNumber(*hs, r.byteSkip) || r.byteSkip < -1)
      return badInput(where, "invalid HeaderSize '" + hs->substr(0, 20) + "'");
  const std::string* file = h.get("ElementDataFile");
  if (!file) return badInput(where, "MetaImage header has no ElementDataFile");
  if (lower(*file) == "local") {
    r.data = path;
    r.offset = h.end;
  } else {
    auto p = dataFileName(where, path, *file);
    if (!p.ok()) return p.error();
    r.data = *p;
  }
  return r;
}

}  // namespace

Result<RawLayout> parseHeader(const std::filesystem::path& path, std::size_t limit) {
  std::string name = lower(path.filename().string());
  std::string text = readPrefix(path, limit + 1);
  bool truncated = text.size() > limit;
  if (truncated) text.resize(limit);
  if (isNrrdName(name)) return parseNrrd(path, text, truncated);
  return parseMeta(path, text, truncated);
}

}  // namespace thinvol::source
