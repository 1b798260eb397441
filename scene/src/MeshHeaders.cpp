#include "MeshHeaders.hpp"

#include "TextNumbers.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

namespace thinvol::detail {

namespace {

constexpr std::size_t kPlyHeaderLimit = 1u << 20;

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

}  // namespace

Result<void> guardPlyHeader(const std::filesystem::path& path, std::uintmax_t fileSize) {
  const std::string where = path.string();
  std::ifstream in(path, std::ios::binary);
  std::string text(kPlyHeaderLimit, '\0');
  in.read(text.data(), std::streamsize(text.size()));
  text.resize(std::size_t(in.gcount()));
  static const std::set<std::string> types = {
      "char",  "uchar",  "short", "ushort", "int",    "uint",    "float",   "double",
      "int8",  "uint8",  "int16", "uint16", "int32",  "uint32",  "float32", "float64"};
  auto bad = [&](int line, const std::string& what) {
    return badInput(where, "not a readable PLY file: header line " + std::to_string(line) + ": " +
                               what);
  };
  std::size_t pos = 0;
  int lineNo = 0;
  bool elements = false, vertex = false, inVertex = false;
  int xyz = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;
    std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> w = words(line);
    if (lineNo == 1) {
      if (line != "ply") return badInput(where, "not a readable PLY file: the first line is not \"ply\"");
      continue;
    }
    if (lineNo == 2) {
      if (w.size() != 3 || w[0] != "format" ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian") ||
          w[2] != "1.0")
        return bad(lineNo, "expected \"format ascii|binary_little_endian|binary_big_endian 1.0\"");
      continue;
    }
    if (w.empty()) return bad(lineNo, "an empty line");
    const std::string& k = w[0];
    if (k == "comment" || k == "obj_info") continue;
    if (k == "end_header") {
      if (!vertex) return badInput(where, "not a readable PLY file: no vertex element");
      if (xyz != 7) return badInput(where, "not a readable PLY file: the vertex element lacks x, y or z");
      return {};
    }
    if (k == "element") {
      std::uint64_t n = 0;
      if (w.size() != 3 || !wholeNumber(w[2], fileSize, n))
        return bad(lineNo, "expected \"element NAME COUNT\" with COUNT at most the file's " +
                               std::to_string(fileSize) + " bytes");
      elements = true;
      inVertex = w[1] == "vertex";
      if (inVertex && vertex) return bad(lineNo, "a second vertex element");
      vertex = vertex || inVertex;
      continue;
    }
    if (k == "property") {
      if (!elements) return bad(lineNo, "a property before any element");
      const bool list = w.size() == 5 && w[1] == "list";
      if (list ? !(types.count(w[2]) && types.count(w[3]))
               : !(w.size() == 3 && types.count(w[1])))
        return bad(lineNo, "expected \"property TYPE NAME\" or \"property list TYPE TYPE NAME\" "
                           "with a PLY type");
      if (inVertex && !list) {
        if (w[2] == "x") xyz |= 1;
        if (w[2] == "y") xyz |= 2;
        if (w[2] == "z") xyz |= 4;
      }
      continue;
    }
    return bad(lineNo, "unknown keyword '" + k.substr(0, 40) + "'");
  }
  return badInput(where, text.size() >= kPlyHeaderLimit
                             ? "not a readable PLY file: no end_header within 1 MiB"
                             : "not a readable PLY file: the header has no end_header");
}

Result<void> guardOffFile(const std::filesystem::path& path, std::uintmax_t fileSize) {
  const std::string where = path.string();
  auto bad = [&](std::uint64_t line, const std::string& what) {
    return badInput(where, "not a readable OFF file: line " + std::to_string(line) + ": " + what);
  };
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::uint64_t n = 0, vertices = 0, faces = 0, seenV = 0, seenF = 0;
  int stage = 0;  // 0: keyword, 1: counts, 2: vertices, 3: faces
  while (std::getline(in, line) && (stage < 3 || seenF < faces)) {
    ++n;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::vector<std::string> w = words(line);
    if (w.empty()) continue;
    if (stage == 0) {
      const std::string& k = w[0];
      if (k.size() < 3 || k.compare(k.size() - 3, 3, "OFF") != 0)
        return bad(n, "expected the OFF keyword");
      if (w.size() > 1 && w[1] == "BINARY")
        return bad(n, "binary OFF is not supported (write PLY or OBJ)");
      // OpenMesh reads the counts from the lines after the keyword's and
      // ignores the rest of that line (found by fuzz_mesh_file: "OFF 0 0"
      // and a face of 4294967295 corners after it).
      if (w.size() > 1) return bad(n, "the counts must follow the OFF keyword on a line of their own");
      stage = 1;
      continue;
    }
    if (stage == 1) {
      if (w.size() < 2 || !wholeNumber(w[0], fileSize, vertices) ||
          !wholeNumber(w[1], fileSize, faces))
        return bad(n, "expected the vertex and face counts (each at most the file's size)");
      stage = vertices > 0 ? 2 : 3;
      continue;
    }
    // OpenMesh reads the numbers as a stream, not by line: a vertex line of
    // fewer than three numbers shifts every later one (found by
    // fuzz_mesh_file: a face count of 4294967295 came out of such a shift).
    if (stage == 2) {
      for (int i = 0; i < 3; ++i) {
        char* end = nullptr;
        const double x = i < int(w.size()) ? std::strtod(w[std::size_t(i)].c_str(), &end) : 0.0;
        if (i >= int(w.size()) || end != w[std::size_t(i)].c_str() + w[std::size_t(i)].size() ||
            !std::isfinite(x))
          return bad(n, "a vertex line that does not start with three finite numbers");
      }
      if (++seenV == vertices) stage = 3;
      continue;
    }
    std::uint64_t corners = 0;
    if (!wholeNumber(w[0], fileSize, corners) || corners < 3 || corners > w.size() - 1)
      return bad(n, "a face whose corner count is not 3 .. the numbers after it on its line");
    // Indices as whole numbers (their range is checked on what OpenMesh
    // delivers, naming the face).
    for (std::size_t i = 1; i <= corners; ++i) {
      std::uint64_t index = 0;
      if (!wholeNumber(w[i], 0x7fffffffu, index))
        return bad(n, "a face corner that is not a whole number");
    }
    ++seenF;
  }
  if (stage < 3 || seenF < faces)
    return badInput(where, "not a readable OFF file: it ends before the " +
                               std::to_string(vertices) + " vertices and " +
                               std::to_string(faces) + " faces it announces");
  return {};
}

namespace {

// A non-zero integer (an OBJ index, relative when negative).
bool objIndex(const std::string& s) {
  std::size_t i = s.size() > 1 && s[0] == '-' ? 1 : 0;
  if (i >= s.size() || s.size() - i > 18 || s[i] == '0') return false;
  for (; i < s.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
  return true;
}

// v, v/t, v//n or v/t/n.
bool objCorner(const std::string& c) {
  const std::size_t a = c.find('/');
  if (a == std::string::npos) return objIndex(c);
  const std::size_t b = c.find('/', a + 1);
  const std::string t = c.substr(a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
  if (!objIndex(c.substr(0, a))) return false;
  if (b == std::string::npos) return objIndex(t);
  return (t.empty() || objIndex(t)) && objIndex(c.substr(b + 1));
}

bool objFace(const std::string& line, std::size_t from) {
  const std::vector<std::string> corners = words(line.substr(from));
  if (corners.size() < 3) return false;
  for (const std::string& c : corners)
    if (!objCorner(c)) return false;
  return true;
}

}  // namespace

ObjVertexLines scanObjVertexLines(const std::filesystem::path& path) {
  ObjVertexLines out;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::uint64_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!out.firstControl)
      for (char ch : line)
        if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t') {
          out.firstControl = n;
          break;
        }
    std::size_t a = line.find_first_not_of(" \t");
    const bool keyword = a != std::string::npos && a + 1 < line.size() &&
                         (line[a + 1] == ' ' || line[a + 1] == '\t');
    if (keyword && line[a] == 'f' && !out.firstBadFace && !objFace(line, a + 1))
      out.firstBadFace = n;
    if (!keyword || line[a] != 'v') continue;
    ++out.count;
    if (out.firstBadLine) continue;
    const char* p = line.c_str() + a + 1;
    bool ok = true;
    for (int i = 0; i < 3 && ok; ++i) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      ok = end != p && std::isfinite(v) && std::abs(v) <= 3.4e38;  // OpenMesh reads floats
      p = end;
    }
    if (!ok) out.firstBadLine = n;
  }
  return out;
}

}  // namespace thinvol::detail
