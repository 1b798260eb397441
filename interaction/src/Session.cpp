// Saving and loading session folders (spec §4). The commit protocol is
// described in Session.hpp: data files go to ".next" names, session.json
// (with their sizes and hashes) is the commit point, then the ".next" files
// are renamed into place.
#include "interaction/Session.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "SessionJson.hpp"
#include "scene/AtomicFile.hpp"

namespace thinvol::interaction {

namespace fs = std::filesystem;
using detail::FileRecord;
using detail::json;
using detail::kCurvedFile;
using detail::kRayLengthsFile;
using detail::SchemaError;
using detail::SessionIndex;

namespace {

constexpr const char* kSessionFile = "session.json";
constexpr const char* kCurvedNext = "curved.next.ply";
constexpr const char* kRayLengthsNext = "ray_lengths.next.csv";
// session.json is a few kB; anything much larger is not ours.
constexpr std::uintmax_t kMaxSessionJsonBytes = 16u << 20;

std::string errnoText() {
  return std::strerror(errno);
}

Result<std::string> readFileBytes(const fs::path& p, std::uintmax_t maxBytes) {
  std::error_code ec;
  std::uintmax_t size = fs::file_size(p, ec);
  if (ec) return ioError(p.string(), "cannot read: " + ec.message());
  if (size > maxBytes)
    return badInput(p.string(), "too large (" + std::to_string(size) + " bytes)");
  std::ifstream f(p, std::ios::binary);
  if (!f) return ioError(p.string(), "cannot open: " + errnoText());
  std::string s(size, '\0');
  f.read(s.data(), std::streamsize(size));
  if (std::uintmax_t(f.gcount()) != size) return ioError(p.string(), "cannot read: short read");
  return s;
}

void fsyncDir(const fs::path& dir) {
  int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// p as a float store keeps it (what curved.ply holds). Through a volatile:
// GCC 12.2 at -O2 vectorizes the x/y pair of
// dvec3(double(float(p.x)), double(float(p.y)), ...) and drops both
// conversions (wrong code, seen here), which made every vertex look moved.
glm::dvec3 roundedToFloat(const glm::dvec3& p) {
  glm::dvec3 r;
  for (int i = 0; i < 3; ++i) {
    volatile float f = float(p[i]);
    r[i] = double(f);
  }
  return r;
}

std::int64_t mtimeNs(const struct stat& st) {
  return std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}

// Shortest decimal that reads back as the same double (std::to_chars): the
// ray lengths survive a save and a load bit for bit. The offset column only
// when some vertex has a non-zero offset (sessions without one are written
// as before).
std::string rayLengthsCsv(const std::vector<double>& front, const std::vector<double>& back,
                          const std::vector<double>& offset) {
  const bool withOffset =
      std::any_of(offset.begin(), offset.end(), [](double o) { return o != 0.0; });
  std::string s = withOffset ? "vertex,front,back,offset\n" : "vertex,front,back\n";
  s.reserve(s.size() + front.size() * (withOffset ? 80 : 56));
  char buf[128];
  for (std::size_t v = 0; v < front.size(); ++v) {
    char* p = buf;
    char* end = buf + sizeof buf;
    p = std::to_chars(p, end, v).ptr;
    *p++ = ',';
    p = std::to_chars(p, end, front[v]).ptr;
    *p++ = ',';
    p = std::to_chars(p, end, back[v]).ptr;
    if (withOffset) {
      *p++ = ',';
      p = std::to_chars(p, end, offset[v]).ptr;
    }
    *p++ = '\n';
    s.append(buf, p);
  }
  return s;
}

// Strict: the exact header, then rows "v,front,back\n" (or
// "v,front,back,offset\n") with v = 0, 1, ... in order, lengths in
// 0 .. 1e6 mm, offsets within 1e6 mm, and a final newline.
Result<void> parseRayLengths(const std::string& s, const std::string& where, std::size_t n,
                             std::vector<double>& front, std::vector<double>& back,
                             std::vector<double>& offset) {
  const std::string plain = "vertex,front,back\n", withOffset = "vertex,front,back,offset\n";
  const bool hasOffset = s.compare(0, withOffset.size(), withOffset) == 0;
  const std::string& header = hasOffset ? withOffset : plain;
  const std::string row = hasOffset ? "expected 'vertex,front,back,offset'"
                                    : "expected 'vertex,front,back'";
  if (s.compare(0, header.size(), header) != 0)
    return badInput(where, "line 1: expected the header 'vertex,front,back' (or "
                           "'vertex,front,back,offset')");
  front.assign(n, 0.0);
  back.assign(n, 0.0);
  offset.assign(n, 0.0);
  const int columns = hasOffset ? 3 : 2;
  const char* p = s.data() + header.size();
  const char* end = s.data() + s.size();
  for (std::size_t v = 0; v < n; ++v) {
    std::string line = "line " + std::to_string(v + 2) + ": ";
    if (p == end)
      return badInput(where, "has " + std::to_string(v) + " vertex rows, the mesh has " +
                                 std::to_string(n) + " vertices");
    std::uint64_t index = 0;
    auto r = std::from_chars(p, end, index);
    if (r.ec != std::errc() || r.ptr == end || *r.ptr != ',') return badInput(where, line + row);
    if (index != v)
      return badInput(where, line + "vertex " + std::to_string(index) + " where vertex " +
                                 std::to_string(v) + " was expected (rows in vertex order)");
    p = r.ptr + 1;
    for (int k = 0; k < columns; ++k) {
      double& out = k == 0 ? front[v] : k == 1 ? back[v] : offset[v];
      auto d = std::from_chars(p, end, out);
      char want = k + 1 < columns ? ',' : '\n';
      if (d.ec != std::errc() || d.ptr == end || *d.ptr != want) return badInput(where, line + row);
      if (k == 2 && !(std::abs(out) <= detail::kMaxRayLength))
        return badInput(where, line + "offset must be finite and within 1e6 mm");
      if (k < 2 && !(out >= 0.0 && out <= detail::kMaxRayLength))
        return badInput(where, line + (k == 0 ? "front" : "back") + " must lie in 0 .. 1e6 mm");
      p = d.ptr + 1;
    }
  }
  if (p != end)
    return badInput(where, "has more rows than the mesh's " + std::to_string(n) + " vertices");
  return {};
}

// The candidate (final or ".next") whose bytes match the record; its bytes.
struct Located {
  fs::path path;
  std::string bytes;
};
Result<Located> locate(const fs::path& dir, const char* finalName, const char* nextName,
                       const FileRecord& rec) {
  std::string reason = "missing";
  for (const bool isFinal : {true, false}) {
    fs::path p = dir / (isFinal ? finalName : nextName);
    std::error_code ec;
    if (!fs::exists(p, ec)) continue;
    std::uintmax_t size = fs::file_size(p, ec);
    if (ec) return ioError(p.string(), "cannot read: " + ec.message());
    if (size != rec.bytes) {
      if (isFinal)
        reason = "is " + std::to_string(size) + " bytes, session.json expects " +
                 std::to_string(rec.bytes) + " (truncated, or from another save)";
      continue;
    }
    auto bytes = readFileBytes(p, rec.bytes);
    if (!bytes.ok()) return bytes.error();
    if (fnv1a64(bytes->data(), bytes->size()) != rec.hash) {
      if (isFinal) reason = "content differs from what session.json records (from another save?)";
      continue;
    }
    return Located{p, std::move(*bytes)};
  }
  return badInput((dir / finalName).string(), reason);
}

// Completes or discards what an interrupted save left: a ".next" file that
// the current session.json vouches for is the committed state and is moved
// into place; any other is an uncommitted leftover. Stale temporary files of
// writeFileAtomically are removed.
Result<void> finishInterruptedSave(const fs::path& dir) {
  std::error_code ec;
  bool changed = false;
  std::vector<fs::path> stale;  // removed after the listing, not during it
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string name = e.path().filename().string();
    for (const char* prefix : {".session.tmp", ".curved.tmp", ".ray_lengths.tmp"})
      if (name.rfind(prefix, 0) == 0) stale.push_back(e.path());
  }
  for (const fs::path& p : stale) fs::remove(p, ec);
  changed = !stale.empty();
  std::optional<SessionIndex> index;
  auto text = readFileBytes(dir / kSessionFile, kMaxSessionJsonBytes);
  if (text.ok()) {
    try {
      index = detail::sessionFromJson(json::parse(*text));
    } catch (const SchemaError&) {
    } catch (const json::exception&) {
    }
  }
  for (auto [finalName, nextName] :
       {std::pair{kCurvedFile, kCurvedNext}, std::pair{kRayLengthsFile, kRayLengthsNext}}) {
    fs::path next = dir / nextName;
    if (!fs::exists(next, ec)) continue;
    bool committed = false;
    if (index) {
      const FileRecord& rec = index->files.at(finalName);
      std::uintmax_t size = fs::file_size(next, ec);
      if (!ec && size == rec.bytes) {
        auto bytes = readFileBytes(next, rec.bytes);
        committed = bytes.ok() && fnv1a64(bytes->data(), bytes->size()) == rec.hash;
      }
    }
    if (committed) {
      if (::rename(next.c_str(), (dir / finalName).c_str()) != 0)
        return ioError((dir / finalName).string(), "cannot rename into place: " + errnoText());
    } else if (!fs::remove(next, ec) && ec) {
      return ioError(next.string(), "cannot remove: " + ec.message());
    }
    changed = true;
  }
  if (changed) fsyncDir(dir);
  return {};
}

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

Result<SessionInputFile> describeInputFile(const fs::path& path) {
  // A remote store (http(s) URL): kept by its URL alone; published scans do
  // not change, and a check would cost a request per input.
  const std::string text = path.string();
  if (text.rfind("http://", 0) == 0 || text.rfind("https://", 0) == 0) {
    SessionInputFile f;
    f.path = text;
    return f;
  }
  std::error_code ec;
  fs::path abs = fs::absolute(path, ec).lexically_normal();
  if (ec) abs = path;
  struct stat st {};
  if (::stat(abs.c_str(), &st) != 0) return ioError(abs.string(), "cannot stat: " + errnoText());
  SessionInputFile f;
  f.path = abs.string();
  f.mtimeNs = mtimeNs(st);
  if (S_ISDIR(st.st_mode)) {
    // A folder of slices: a change to any slice changes the sum or an mtime.
    for (const auto& e : fs::directory_iterator(abs, ec)) {
      struct stat fst {};
      if (::stat(e.path().c_str(), &fst) != 0 || !S_ISREG(fst.st_mode)) continue;
      f.size += std::uint64_t(fst.st_size);
      f.mtimeNs = std::max(f.mtimeNs, mtimeNs(fst));
    }
    if (ec) return ioError(abs.string(), "cannot list: " + ec.message());
  } else {
    f.size = std::uint64_t(st.st_size);
  }
  return f;
}

Result<void> saveSession(const fs::path& dir, const SessionSettings& settings,
                         const std::vector<glm::dvec3>& curved, const std::vector<Face>& faces,
                         const std::vector<double>& front, const std::vector<double>& back,
                         const std::vector<double>& offset) {
  CHECK(front.size() == curved.size() && back.size() == curved.size());
  CHECK(offset.empty() || offset.size() == curved.size());
  // An edit that left a value no session can hold is refused before
  // anything is written: the folder stays as it was and loads.
  const auto refuse = [&](std::size_t v, const char* what) {
    return badInput(dir.string(), "vertex " + std::to_string(v) + ": " + what +
                                      "; the session was not written");
  };
  for (std::size_t v = 0; v < front.size(); ++v) {
    if (!(front[v] >= 0.0 && back[v] >= 0.0 && front[v] <= detail::kMaxRayLength &&
          back[v] <= detail::kMaxRayLength))
      return refuse(v, "a ray length is negative, not finite or beyond 1e6 mm");
    if (!offset.empty() && !(std::abs(offset[v]) <= detail::kMaxRayLength))
      return refuse(v, "the slab offset is not finite or beyond 1e6 mm");
    for (int i = 0; i < 3; ++i)
      if (!(std::abs(curved[v][i]) <= detail::kMaxCoordinate))
        return refuse(v, "M_curv's position is not finite or beyond 1e9 mm");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return ioError(dir.string(), "cannot create the session folder: " + ec.message());
  TV_TRY(finishInterruptedSave(dir));

  SessionIndex index;
  index.settings = settings;
  index.vertices = curved.size();
  index.faces = faces.size();
  // curved.ply: OpenMesh writes it (binary, float); hash what it wrote.
  TV_TRY(writeMesh(dir / kCurvedNext, curved, faces));
  auto ply = readFileBytes(dir / kCurvedNext, std::uintmax_t(-1));
  if (!ply.ok()) return ply.error();
  index.files[kCurvedFile] = FileRecord{ply->size(), fnv1a64(ply->data(), ply->size())};
  std::string csv = rayLengthsCsv(front, back, offset);
  index.files[kRayLengthsFile] = FileRecord{csv.size(), fnv1a64(csv.data(), csv.size())};
  TV_TRY(writeBytesAtomically(dir / kRayLengthsNext, csv.data(), csv.size()));
  // The commit point: from here on the new state is the session.
  std::string text = detail::sessionToJson(index).dump(2) + "\n";
  TV_TRY(writeBytesAtomically(dir / kSessionFile, text.data(), text.size()));
  for (auto [nextName, finalName] :
       {std::pair{kCurvedNext, kCurvedFile}, std::pair{kRayLengthsNext, kRayLengthsFile}})
    if (::rename((dir / nextName).c_str(), (dir / finalName).c_str()) != 0)
      return ioError((dir / finalName).string(), "cannot rename into place: " + errnoText());
  fsyncDir(dir);
  return {};
}

Result<void> saveSession(const fs::path& dir, const SessionSettings& settings, const Shell& shell) {
  return saveSession(dir, settings, shell.mesh.curved, shell.mesh.faces, shell.front, shell.back,
                     shell.offset);
}

Result<SessionData> loadSession(const fs::path& dir) {
  const fs::path jsonPath = dir / kSessionFile;
  const std::string where = jsonPath.string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return ioError(dir.string(), "not a session folder (missing)");
  if (!fs::exists(jsonPath, ec)) return badInput(where, "missing: not a session folder");
  auto text = readFileBytes(jsonPath, kMaxSessionJsonBytes);
  if (!text.ok()) return text.error();
  json parsed;
  try {
    parsed = json::parse(*text);
  } catch (const json::exception& e) {
    // nlohmann's message: "[json.exception.parse_error.101] parse error at line 1, ..."
    // (or out_of_range.406 for a number such as 1e999).
    std::string m = e.what();
    std::size_t b = m.find("] ");
    return badInput(where, "not valid JSON: " + (b == std::string::npos ? m : m.substr(b + 2)));
  }
  SessionIndex index;
  try {
    index = detail::sessionFromJson(parsed);
  } catch (const SchemaError& e) {
    return badInput(where, e.what);
  } catch (const json::exception& e) {
    return badInput(where, std::string("unexpected content: ") + e.what());
  }

  SessionData data;
  data.settings = index.settings;
  const std::size_t n = std::size_t(index.vertices);
  auto ply = locate(dir, kCurvedFile, kCurvedNext, index.files.at(kCurvedFile));
  if (!ply.ok()) return ply.error();
  auto mesh = readMesh(ply->path);
  if (!mesh.ok()) return mesh.error();
  if (mesh->positions.size() != n || mesh->faces.size() != index.faces)
    return badInput(ply->path.string(), std::to_string(mesh->positions.size()) + " vertices and " +
                                            std::to_string(mesh->faces.size()) +
                                            " faces, session.json says " + std::to_string(n) +
                                            " and " + std::to_string(index.faces));
  for (const Face& f : mesh->faces)
    for (std::uint32_t v : f)
      if (v >= n) return badInput(ply->path.string(), "face index out of range");
  auto csv = locate(dir, kRayLengthsFile, kRayLengthsNext, index.files.at(kRayLengthsFile));
  if (!csv.ok()) return csv.error();
  TV_TRY(parseRayLengths(csv->bytes, csv->path.string(), n, data.front, data.back, data.offset));
  data.curved = std::move(mesh->positions);
  data.faces = std::move(mesh->faces);

  // The inputs must be the files the session was made from.
  const SessionInputs& in = data.settings.inputs;
  for (auto [role, file] : {std::pair{"volume", &in.volume}, std::pair{"curved", &in.curved},
                            std::pair{"flat", &in.flat}}) {
    if (!*file) continue;
    const SessionInputFile& was = **file;
    auto now = describeInputFile(was.path);
    if (!now.ok())
      return badInput(where, std::string("input ") + role + " " + was.path + " is missing");
    if (now->size != was.size)
      return badInput(where, std::string("input ") + role + " " + was.path +
                                 " changed since the session was saved (size " +
                                 std::to_string(now->size) + " bytes, was " +
                                 std::to_string(was.size) + ")");
    if (now->mtimeNs != was.mtimeNs)
      return badInput(where, std::string("input ") + role + " " + was.path +
                                 " changed since the session was saved (modification time " +
                                 std::to_string(now->mtimeNs) + " ns, was " +
                                 std::to_string(was.mtimeNs) + ")");
  }
  return data;
}

Result<Shell> restoreShell(const SessionData& data, MeshPair inputs, const std::string& sessionName,
                           const FrameTolerances& tol) {
  if (inputs.curved.size() != data.curved.size())
    return badInput(sessionName, "the session has " + std::to_string(data.curved.size()) +
                                     " vertices, its inputs' mesh " +
                                     std::to_string(inputs.curved.size()));
  if (inputs.faces.size() != data.faces.size())
    return badInput(sessionName, "the session has " + std::to_string(data.faces.size()) +
                                     " faces, its inputs' mesh " +
                                     std::to_string(inputs.faces.size()));
  for (std::size_t f = 0; f < data.faces.size(); ++f)
    if (data.faces[f] != inputs.faces[f])
      return badInput(sessionName, "face " + std::to_string(f) + " differs from the inputs' mesh");
  for (std::size_t v = 0; v < data.curved.size(); ++v) {
    // Unmoved vertices keep the input's double position (see Session.hpp).
    if (roundedToFloat(inputs.curved[v]) != data.curved[v]) inputs.curved[v] = data.curved[v];
  }
  Shell shell = Shell::build(std::move(inputs), 0.0, 0.0, tol);
  shell.front = data.front;
  shell.back = data.back;
  if (data.offset.size() == shell.vertexCount()) shell.offset = data.offset;
  return shell;
}

}  // namespace thinvol::interaction
