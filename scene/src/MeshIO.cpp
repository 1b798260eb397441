// readMesh / writeMesh through OpenMesh's readers and writers.
//
// OpenMesh's own mesh types refuse faces that would make a non-manifold
// ("complex") edge, so we read through a recording BaseImporter that keeps
// every vertex and face exactly as the reader delivers them, and write
// through a BaseExporter over our arrays. All parsing is OpenMesh's: we only
// check what its readers deliver (see readMesh for what that cannot catch).
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/exporter/BaseExporter.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <streambuf>

#include "LibraryOutput.hpp"
#include "MeshHeaders.hpp"
#include "scene/AtomicFile.hpp"
#include "scene/Mesh.hpp"
#include "scene/ReaderCrash.hpp"

namespace thinvol {

namespace {

namespace OM = OpenMesh;
namespace OMIO = OpenMesh::IO;

enum class MeshFormat { Obj, Ply, Off, Stl };

std::optional<MeshFormat> formatOf(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".obj") return MeshFormat::Obj;
  if (ext == ".ply") return MeshFormat::Ply;
  if (ext == ".off") return MeshFormat::Off;
  if (ext == ".stl") return MeshFormat::Stl;
  return std::nullopt;
}

const char* formatName(MeshFormat f) {
  switch (f) {
    case MeshFormat::Obj:
      return "OBJ";
    case MeshFormat::Ply:
      return "PLY";
    case MeshFormat::Off:
      return "OFF";
    case MeshFormat::Stl:
      return "STL";
  }
  return "?";
}

Error unknownFormat(const std::filesystem::path& path) {
  return badInput(path.string(), "unknown mesh format '" + path.extension().string() +
                                     "': use .obj, .ply, .off or .stl");
}

// OpenMesh's IOManager is one global object whose readers keep state per
// read (the OBJ reader's path and materials), so reads and writes are
// serialised. Its log streams go to std::cerr; the user should see our one
// line only.
std::unique_lock<std::mutex> lockOpenMesh() {
  static std::mutex mutex;
  std::unique_lock<std::mutex> lock(mutex);
  static bool silenced = false;
  if (!silenced) {
    ::omerr().disable();
    ::omlog().disable();
    ::omout().disable();
    silenced = true;
  }
  return lock;
}

// Thrown by the importer to stop a reader that delivers more than the file
// can hold.
struct ReaderRanAway {};

// Records what a reader delivers, nothing more.
class RecordingImporter final : public OMIO::BaseImporter {
 public:
  // Every vertex, face and face corner takes at least one byte in any of the
  // formats, but OpenMesh's OFF and PLY readers trust the counts in the
  // header and, past the end of a short or unreadable file, go on making up
  // vertices and faces (for a count of 4e9, until memory runs out). More
  // than `limit` (the file size) aborts the read.
  explicit RecordingImporter(std::uintmax_t limit) : limit_(limit) {}

  // The OFF and PLY readers announce the header's counts here first.
  void reserve(unsigned int nV, unsigned int, unsigned int nF) override {
    if (std::uintmax_t(nV) + nF > limit_) throw ReaderRanAway{};
  }

  std::vector<glm::dvec3> positions;
  std::vector<std::vector<std::int64_t>> faces;
  std::vector<glm::dvec2> texcoords;
  std::vector<char> hasTexcoord;
  std::optional<std::size_t> texcoordConflict;

  OM::VertexHandle add_vertex(const OM::Vec3f& p) override { return push({p[0], p[1], p[2]}); }
  OM::VertexHandle add_vertex(const OM::Vec3d& p) override { return push({p[0], p[1], p[2]}); }
  OM::VertexHandle add_vertex() override { return push(glm::dvec3(0.0)); }
  void set_point(OM::VertexHandle v, const OM::Vec3f& p) override {
    if (valid(v)) positions[std::size_t(v.idx())] = {p[0], p[1], p[2]};
  }
  OM::FaceHandle add_face(const VHandles& vs) override {
    count(1 + vs.size());
    std::vector<std::int64_t> f;
    for (const OM::VertexHandle& v : vs) f.push_back(v.idx());
    faces.push_back(std::move(f));
    return OM::FaceHandle(int(faces.size() - 1));
  }
  // The OBJ reader calls this once per face corner that has a vt index, in
  // file order; the first vertex given two different UVs is remembered.
  void set_texcoord(OM::VertexHandle v, const OM::Vec2f& t) override {
    if (!valid(v)) return;
    const std::size_t i = std::size_t(v.idx());
    const glm::dvec2 uv(t[0], t[1]);
    if (hasTexcoord[i] && texcoords[i] != uv && !texcoordConflict) texcoordConflict = i;
    texcoords[i] = uv;
    hasTexcoord[i] = 1;
  }
  std::size_t n_vertices() const override { return positions.size(); }
  std::size_t n_faces() const override { return faces.size(); }
  std::size_t n_edges() const override { return 0; }

  // Connectivity, normals, colours, status and materials are not needed.
  OM::HalfedgeHandle add_edge(OM::VertexHandle, OM::VertexHandle) override {
    return OM::HalfedgeHandle();
  }
  OM::FaceHandle add_face(OM::HalfedgeHandle) override { return OM::FaceHandle(); }
  void add_face_texcoords(OM::FaceHandle, OM::VertexHandle,
                          const std::vector<OM::Vec2f>&) override {}
  void add_face_texcoords(OM::FaceHandle, OM::VertexHandle,
                          const std::vector<OM::Vec3f>&) override {}
  void set_face_texindex(OM::FaceHandle, int) override {}
  void set_halfedge(OM::VertexHandle, OM::HalfedgeHandle) override {}
  void set_normal(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_normal(OM::VertexHandle, const OM::Vec3d&) override {}
  void set_color(OM::VertexHandle, const OM::Vec3uc&) override {}
  void set_color(OM::VertexHandle, const OM::Vec4uc&) override {}
  void set_color(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_color(OM::VertexHandle, const OM::Vec4f&) override {}
  void set_status(OM::VertexHandle, const OM::Attributes::StatusInfo&) override {}
  void set_next(OM::HalfedgeHandle, OM::HalfedgeHandle) override {}
  void set_face(OM::HalfedgeHandle, OM::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec2f&) override {}
  void set_texcoord(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec3f&) override {}
  void set_status(OM::HalfedgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3f&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4f&) override {}
  void set_status(OM::EdgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3f&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3d&) override {}
  void set_color(OM::FaceHandle, const OM::Vec3uc&) override {}
  void set_color(OM::FaceHandle, const OM::Vec4uc&) override {}
  void set_color(OM::FaceHandle, const OM::Vec3f&) override {}
  void set_color(OM::FaceHandle, const OM::Vec4f&) override {}
  void set_status(OM::FaceHandle, const OM::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  void count(std::size_t n) {
    delivered_ += n;
    if (delivered_ > limit_) throw ReaderRanAway{};
  }
  OM::VertexHandle push(const glm::dvec3& p) {
    count(1);
    positions.push_back(p);
    texcoords.emplace_back(0.0);
    hasTexcoord.push_back(0);
    return OM::VertexHandle(int(positions.size() - 1));
  }
  // Readers pass indices straight from the file (the OBJ reader sets
  // texcoords of out-of-range vertices), so never trust a handle.
  bool valid(OM::VertexHandle v) const {
    return v.idx() >= 0 && std::size_t(v.idx()) < positions.size();
  }
  std::uintmax_t limit_, delivered_ = 0;
};

// Presents our arrays to a writer. OpenMesh 9's writers take points as
// Vec3f (point(), never pointd()), so files hold float precision.
class ArrayExporter final : public OMIO::BaseExporter {
 public:
  ArrayExporter(const std::vector<glm::dvec3>& p, const std::vector<Face>& f,
                const std::vector<glm::dvec2>* uv)
      : p_(p), f_(f), uv_(uv) {}

  OM::Vec3f point(OM::VertexHandle v) const override { return OM::Vec3f(pointd(v)); }
  OM::Vec3d pointd(OM::VertexHandle v) const override {
    const glm::dvec3& p = p_[std::size_t(v.idx())];
    return {p.x, p.y, p.z};
  }
  bool is_point_double() const override { return true; }
  OM::Vec2f texcoord(OM::VertexHandle v) const override {
    if (!uv_) return {0.f, 0.f};
    const glm::dvec2& t = (*uv_)[std::size_t(v.idx())];
    return {float(t.x), float(t.y)};
  }
  unsigned int get_vhandles(OM::FaceHandle fh, std::vector<OM::VertexHandle>& vs) const override {
    vs.clear();
    for (std::uint32_t i : f_[std::size_t(fh.idx())]) vs.emplace_back(int(i));
    return 3;
  }
  std::size_t n_vertices() const override { return p_.size(); }
  std::size_t n_faces() const override { return f_.size(); }
  std::size_t n_edges() const override { return 0; }
  bool is_triangle_mesh() const override { return true; }
  bool has_vertex_texcoords() const override { return uv_ != nullptr; }
  // The PLY writer walks the kernel's custom properties; ours has none.
  const OM::BaseKernel* kernel() override { return &kernel_; }

  // Normals, colours, status and halfedges are never written.
  OM::Vec3f normal(OM::VertexHandle) const override { return {0.f, 0.f, 0.f}; }
  OM::Vec3d normald(OM::VertexHandle) const override { return {0.0, 0.0, 0.0}; }
  bool is_normal_double() const override { return false; }
  OM::Vec3uc color(OM::VertexHandle) const override { return {0, 0, 0}; }
  OM::Vec4uc colorA(OM::VertexHandle) const override { return {0, 0, 0, 0}; }
  OM::Vec3ui colori(OM::VertexHandle) const override { return {0, 0, 0}; }
  OM::Vec4ui colorAi(OM::VertexHandle) const override { return {0, 0, 0, 0}; }
  OM::Vec3f colorf(OM::VertexHandle) const override { return {0.f, 0.f, 0.f}; }
  OM::Vec4f colorAf(OM::VertexHandle) const override { return {0.f, 0.f, 0.f, 0.f}; }
  OM::Vec2f texcoord(OM::HalfedgeHandle) const override { return {0.f, 0.f}; }
  OM::Attributes::StatusInfo status(OM::VertexHandle) const override { return {}; }
  OM::HalfedgeHandle getHeh(OM::FaceHandle, OM::VertexHandle) const override {
    return OM::HalfedgeHandle();
  }
  unsigned int get_face_texcoords(std::vector<OM::Vec2f>& t) const override {
    t.clear();
    return 0;
  }
  OM::Vec3f normal(OM::FaceHandle) const override { return {0.f, 0.f, 0.f}; }
  OM::Vec3d normald(OM::FaceHandle) const override { return {0.0, 0.0, 0.0}; }
  OM::Vec3uc color(OM::FaceHandle) const override { return {0, 0, 0}; }
  OM::Vec4uc colorA(OM::FaceHandle) const override { return {0, 0, 0, 0}; }
  OM::Vec3ui colori(OM::FaceHandle) const override { return {0, 0, 0}; }
  OM::Vec4ui colorAi(OM::FaceHandle) const override { return {0, 0, 0, 0}; }
  OM::Vec3f colorf(OM::FaceHandle) const override { return {0.f, 0.f, 0.f}; }
  OM::Vec4f colorAf(OM::FaceHandle) const override { return {0.f, 0.f, 0.f, 0.f}; }
  OM::Attributes::StatusInfo status(OM::FaceHandle) const override { return {}; }
  OM::Vec3uc color(OM::EdgeHandle) const override { return {0, 0, 0}; }
  OM::Vec4uc colorA(OM::EdgeHandle) const override { return {0, 0, 0, 0}; }
  OM::Vec3ui colori(OM::EdgeHandle) const override { return {0, 0, 0}; }
  OM::Vec4ui colorAi(OM::EdgeHandle) const override { return {0, 0, 0, 0}; }
  OM::Vec3f colorf(OM::EdgeHandle) const override { return {0.f, 0.f, 0.f}; }
  OM::Vec4f colorAf(OM::EdgeHandle) const override { return {0.f, 0.f, 0.f, 0.f}; }
  OM::Attributes::StatusInfo status(OM::EdgeHandle) const override { return {}; }
  int get_halfedge_id(OM::VertexHandle) override { return -1; }
  int get_halfedge_id(OM::FaceHandle) override { return -1; }
  int get_next_halfedge_id(OM::HalfedgeHandle) override { return -1; }
  int get_to_vertex_id(OM::HalfedgeHandle) override { return -1; }
  int get_face_id(OM::HalfedgeHandle) override { return -1; }
  OM::Attributes::StatusInfo status(OM::HalfedgeHandle) const override { return {}; }

 private:
  const std::vector<glm::dvec3>& p_;
  const std::vector<Face>& f_;
  const std::vector<glm::dvec2>* uv_;
  OM::BaseKernel kernel_;
};

Result<void> checkReadableFile(const std::filesystem::path& path) {
  const std::string where = path.string();
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) return ioError(where, "no such file");
  if (std::filesystem::is_directory(st)) return ioError(where, "is a folder, not a mesh file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return ioError(where, std::string("cannot open: ") + std::strerror(errno));
  return {};
}

// Per-vertex UVs from what the reader handed the importer.
Result<void> perVertexUV(const RecordingImporter& om, const OMIO::Options& read, MeshFormat format,
                         RawMesh& m, const std::string& where) {
  const std::size_t n = m.positions.size();
  if (format == MeshFormat::Ply) {
    if (std::find(om.hasTexcoord.begin(), om.hasTexcoord.end(), 0) != om.hasTexcoord.end())
      return badInput(where, "the file has no per-vertex texture coordinates (u, v)");
    m.uv = om.texcoords;
    return {};
  }
  if (format != MeshFormat::Obj)
    return badInput(where, std::string(formatName(format)) +
                               " files carry no texture coordinates; use an OBJ with vt lines");
  // The OBJ reader reports VertexTexCoord back when the file has vt lines.
  if (!read.vertex_has_texcoord())
    return badInput(where, "the file has no texture coordinates (vt lines)");
  if (om.texcoordConflict)
    return badInput(where, "vertex " + std::to_string(*om.texcoordConflict) +
                               " has several texture coordinates; --flat-from-uv needs one "
                               "per vertex");
  std::vector<char> used(n, 0);
  for (const Face& f : m.faces)
    for (std::uint32_t v : f) used[v] = 1;
  // A vertex no face uses is reported by validation as unused.
  for (std::size_t v = 0; v < n; ++v)
    if (used[v] && !om.hasTexcoord[v])
      return badInput(where, "vertex " + std::to_string(v) +
                                 " has no texture coordinate; --flat-from-uv needs one per vertex");
  m.uv = om.texcoords;
  return {};
}
}  // namespace

// All parsing is OpenMesh's. What its readers deliver is checked here: no
// vertices, non-finite coordinates, face indices out of range, dropped binary
// STL facets and, with wantUV, one UV per vertex. What OpenMesh reads past
// unseen stays unseen here: its OBJ reader skips a vertex it cannot read
// ("nan", two coordinates, beyond the float range: later indices shift) and
// drops repeated indices in a face (a face left with two vertices goes); its
// OFF and ASCII PLY readers go on after an unreadable number with values
// left from before or uninitialised; ASCII STL facets whose corners merge
// are dropped. Validation (MeshValidation.cpp) catches most of what follows.
//
// Coordinates come through OpenMesh as float (its readers parse into Vec3f
// and its PLY reader narrows double properties), so they are exact to about
// 1e-7 relative.
Result<RawMesh> readMesh(const std::filesystem::path& path, bool wantUV) {
  ReadingFile reading(path.string());
  const std::string where = path.string();
  TV_TRY(checkReadableFile(path));
  const std::optional<MeshFormat> format = formatOf(path);
  if (!format) return unknownFormat(path);
  const std::string notReadable = std::string("not a readable ") + formatName(*format) + " file";
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return ioError(where, "cannot read the file: " + ec.message());
  if (size == 0) return badInput(where, "the file is empty: no vertices");

  if (*format == MeshFormat::Ply) TV_TRY(detail::guardPlyHeader(path, size));
  if (*format == MeshFormat::Off) TV_TRY(detail::guardOffFile(path, size));
  std::optional<detail::ObjVertexLines> objLines;
  if (*format == MeshFormat::Obj) {
    objLines = detail::scanObjVertexLines(path);
    if (objLines->firstControl)
      return badInput(where, notReadable + ": line " + std::to_string(*objLines->firstControl) +
                                 ": a control byte (an OBJ file is text)");
    if (objLines->firstBadFace)
      return badInput(where, "line " + std::to_string(*objLines->firstBadFace) +
                                 ": a face that is not three or more corners v, v/t, v//n or "
                                 "v/t/n (non-zero integers)");
  }

  RecordingImporter om(size);
  OMIO::Options options;
  if (wantUV && (*format == MeshFormat::Obj || *format == MeshFormat::Ply))
    options += OMIO::Options::VertexTexCoord;
  {
    auto lock = lockOpenMesh();
    // Some of its readers write to std::cerr past omerr() (the PLY
    // reader: "Unsupported entry type"): the user sees our one line.
    detail::LibraryOutput mute;
    bool ok = false;
    try {
      if (*format == MeshFormat::Ply) {
        // OpenMesh's PLY header loop stops only at "end_header" or a bad
        // stream: a header without one, or with an unreadable number, spins
        // forever (growing). No valid PLY makes its reader fail a read, so a
        // stream that throws on failure ends those loops, and reads in the
        // body that fail ("nan", truncation) are not read past either.
        std::ifstream in(path, std::ios::binary);
        in.exceptions(std::ios::failbit | std::ios::badbit);
        ok = OMIO::IOManager().read(in, "ply", om, options);
      } else {
        ok = OMIO::IOManager().read(path.string(), om, options);
      }
    } catch (const ReaderRanAway&) {
      return badInput(where, notReadable + ": it ends before the vertices and faces it announces");
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok) return badInput(where, notReadable);
  }

  RawMesh m;
  m.positions = std::move(om.positions);
  if (objLines) {
    // OpenMesh skips a vertex line it cannot read; every later index shifts.
    const detail::ObjVertexLines& v = *objLines;
    if (v.firstBadLine)
      return badInput(where, "line " + std::to_string(*v.firstBadLine) +
                                 ": a vertex that is not three finite numbers");
    if (v.count != m.positions.size())
      return badInput(where, notReadable + ": " + std::to_string(v.count) + " vertex lines, " +
                                 std::to_string(m.positions.size()) + " vertices read");
  }
  if (m.positions.empty()) return badInput(where, notReadable + ": no vertices found");
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    const glm::dvec3& p = m.positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return badInput(where, "vertex " + std::to_string(i) + " has a non-finite coordinate");
  }
  // OpenMesh merges STL corners by position and drops a facet whose corners
  // merge. A binary STL is 84 bytes plus 50 per facet (OpenMesh's own test
  // for binary), so there the drop shows; an ASCII STL drops it unseen.
  if (*format == MeshFormat::Stl && options.is_binary() && size >= 84) {
    const std::uintmax_t facets = (size - 84) / 50;
    if (om.faces.size() != facets)
      return badInput(where,
                      std::to_string(facets - std::min<std::uintmax_t>(facets, om.faces.size())) +
                          " of the " + std::to_string(facets) +
                          " facets are degenerate (two corners at the same point)");
  }

  // OpenMesh passes indices on unchecked.
  const auto n = std::int64_t(m.positions.size());
  for (std::size_t f = 0; f < om.faces.size(); ++f)
    for (std::int64_t v : om.faces[f])
      if (v < 0 && *format == MeshFormat::Obj) {
        // Index 0, or a relative index (-k) reaching back past the first vertex.
        return badInput(where, "face " + std::to_string(f) +
                                   " refers to a vertex before the first (OBJ counts from 1)");
      } else if (v < 0 || v >= n) {
        // OBJ counts from 1; show the index as the file has it.
        const std::int64_t shown = *format == MeshFormat::Obj ? v + 1 : v;
        return badInput(where, "face " + std::to_string(f) + " refers to vertex " +
                                   std::to_string(shown) + ", but the file has only " +
                                   std::to_string(n) + " vertices");
      }

  // Fan polygons from their first corner; validation sees what the file says.
  for (const auto& poly : om.faces)
    for (std::size_t i = 1; i + 1 < poly.size(); ++i)
      m.faces.push_back(
          {std::uint32_t(poly[0]), std::uint32_t(poly[i]), std::uint32_t(poly[i + 1])});

  if (wantUV) TV_TRY(perVertexUV(om, options, *format, m, where));
  return m;
}

Result<void> writeMesh(const std::filesystem::path& path, const std::vector<glm::dvec3>& positions,
                       const std::vector<Face>& faces, const std::vector<glm::dvec2>* uv) {
  const std::optional<MeshFormat> format = formatOf(path);
  if (!format) return unknownFormat(path);
  if (uv && *format != MeshFormat::Obj && *format != MeshFormat::Ply)
    return Error{ErrorCode::Unsupported, path.string(),
                 "texture coordinates can be written to OBJ or PLY only"};
  CHECK(!uv || uv->size() == positions.size());
  for (const Face& f : faces)
    for (std::uint32_t v : f) CHECK_MSG(v < positions.size(), "face index out of range");

  ArrayExporter exporter(positions, faces, uv);
  OMIO::Options options;
  if (uv) options += OMIO::Options::VertexTexCoord;
  // PLY and STL binary: compact and exact for the floats OpenMesh writes.
  if (*format == MeshFormat::Ply || *format == MeshFormat::Stl) options += OMIO::Options::Binary;
  return writeFileAtomically(path, [&](const std::filesystem::path& tmp) -> Result<void> {
    auto lock = lockOpenMesh();
    // 17 significant digits: the written text reads back as the same float.
    if (!OMIO::IOManager().write(tmp.string(), exporter, options, 17))
      return ioError(path.string(), "OpenMesh could not write the file");
    return {};
  });
}

}  // namespace thinvol
