#include "SceneInputs.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>

#include "Progress.hpp"
#include "scene/Flatten.hpp"
#include "scene/Mesh.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol::app {

void addSceneInputOptions(CLI::App& cmd, SceneInputOptions& o) {
  cmd.add_option("--demo", o.demo, "Built-in phantom: scroll, papyrus, dome, battery")
      ->group("Data");
  cmd.add_option("--volume", o.volume,
                 "Volume file or folder (NRRD, NIfTI, MetaImage, TIFF, DICOM, raw)")
      ->group("Data");
  cmd.add_option("--curved", o.curved, "M_curv mesh (OBJ, PLY, OFF, STL)")->group("Data");
  cmd.add_option("--flat", o.flat, "M_flat mesh, same vertices and faces as M_curv")->group("Data");
  cmd.add_flag("--flat-from-uv", o.flatFromUV,
               "Take M_flat from the OBJ texture coordinates of --curved")
      ->group("Data");
  cmd.add_option("--save-flat", o.saveFlat,
                 "Write the M_flat in use (e.g. the one flattened from --curved alone)")
      ->group("Data");
  cmd.add_option("--mesh-units", o.meshUnits, "Units of M_curv coordinates")
      ->check(CLI::IsMember({"physical", "voxel"}))
      ->default_str("physical")
      ->group("Data");
  cmd.add_option("--mesh-space", o.meshSpace,
                 "Physical M_curv coordinates in LPS (DICOM, ITK, Slicer's files) or RAS (x and y "
                 "negated on load)")
      ->check(CLI::IsMember({"lps", "ras"}))
      ->default_str("lps")
      ->group("Data");
  cmd.add_option("--dims", o.dims, "Raw volume: dimensions X,Y,Z")
      ->delimiter(',')
      ->expected(3)
      ->group("Raw volume");
  cmd.add_option("--type", o.type, "Raw volume: voxel type")
      ->check(CLI::IsMember({"uint8", "int16", "uint16", "float32"}))
      ->group("Raw volume");
  cmd.add_option("--spacing", o.spacing, "Raw volume: voxel spacing X,Y,Z in mm")
      ->delimiter(',')
      ->expected(3)
      ->group("Raw volume");
  cmd.add_option("--raw-header-bytes", o.rawHeaderBytes, "Raw volume: bytes to skip")
      ->group("Raw volume");
  cmd.add_flag("--big-endian", o.bigEndian, "Raw volume: big-endian voxels")->group("Raw volume");
  cmd.add_option("--max-memory", o.maxMemory,
                 "Memory budget for the volume, e.g. 8G (default: half of physical memory)")
      ->group("Data");
  cmd.add_option("--level", o.level, "OME-Zarr stores: the resolution level to read (0 = finest)")
      ->check(CLI::Range(0, 63))
      ->group("Data");
  cmd.add_option("--cache-dir", o.cacheDir,
                 "http(s) stores: keep what is fetched in this folder (checked, reused by later "
                 "runs)")
      ->group("Data");
  cmd.add_option("--cache-dir-size", o.cacheDirSize,
                 "Size limit of --cache-dir, e.g. 50G (default 10G; least recently used first out)")
      ->group("Data");
}

namespace {

Result<VolumeLoadOptions> volumeOptions(const SceneInputOptions& o) {
  VolumeLoadOptions vo;
  vo.level = o.level;
  vo.cacheDir = o.cacheDir;
  if (!o.cacheDirSize.empty()) {
    auto bytes = parseByteSize(o.cacheDirSize);
    if (!bytes || *bytes == 0)
      return badInput("--cache-dir-size", "not a size: '" + o.cacheDirSize + "' (e.g. 50G)");
    if (o.cacheDir.empty()) return badInput("--cache-dir-size", "needs --cache-dir");
    vo.cacheDirBytes = *bytes;
  }
  if (!o.maxMemory.empty()) {
    auto bytes = parseByteSize(o.maxMemory);
    if (!bytes || *bytes == 0)
      return badInput("--max-memory", "not a size: '" + o.maxMemory + "' (e.g. 8G, 512M)");
    vo.maxMemoryBytes = *bytes;
  }
  if (!o.dims.empty() || !o.type.empty()) {
    if (o.dims.size() != 3 || o.type.empty())
      return badInput("--dims", "a raw volume needs --dims X,Y,Z and --type");
    RawVolumeSpec raw;
    raw.dims = glm::ivec3(o.dims[0], o.dims[1], o.dims[2]);
    raw.type = o.type == "uint8"    ? VoxelType::U8
               : o.type == "int16"  ? VoxelType::I16
               : o.type == "uint16" ? VoxelType::U16
                                    : VoxelType::F32;
    if (o.spacing.size() == 3) raw.spacing = glm::dvec3(o.spacing[0], o.spacing[1], o.spacing[2]);
    raw.headerBytes = o.rawHeaderBytes;
    raw.bigEndian = o.bigEndian;
    vo.raw = raw;
  }
  return vo;
}

// M_curv as given -> the volume's physical LPS space (--mesh-units,
// --mesh-space).
void toVolumeSpace(const SceneInputOptions& o, const Volume& volume,
                   std::vector<glm::dvec3>& curved) {
  if (o.meshUnits == "voxel")
    for (auto& p : curved) p = volume.indexToPhysical(p);
  else if (o.meshSpace == "ras")
    for (auto& p : curved) p = glm::dvec3(-p.x, -p.y, p.z);
}

// No M_flat given: flatten M_curv with ARAP (issue 7), then validate the
// pair as any other.
Result<MeshPair> flattenOnLoad(const SceneInputOptions& o, const Volume& volume,
                               std::vector<std::string>& warnings) {
  auto raw = readMesh(o.curved);
  if (!raw.ok()) return raw.error();
  MeshPair pair;
  pair.curved = std::move(raw->positions);
  pair.faces = std::move(raw->faces);
  toVolumeSpace(o, volume, pair.curved);
  FlattenOptions fo;
  Progress progress("flatten", o.quiet);
  fo.progress = [&](double f) { progress.update(f); };
  auto flat = flattenMesh(pair.curved, pair.faces, fo, o.curved);
  if (!flat.ok()) return flat.error();
  progress.finish();
  pair.flat = std::move(flat->flat);
  TV_TRY(validateMeshPair(pair, o.curved, o.curved + " (flattened)", &warnings));
  DistortionStats d = measureDistortion(pair);
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "no --flat given; flattened M_curv with ARAP (%d iterations, edge length RMS "
                "error %.3g %%, area ratio %.3g..%.3g)",
                flat->iterations, 100.0 * d.edgeRmsRelative, d.areaRatioMin, d.areaRatioMax);
  warnings.push_back(o.curved + ": " + buf);
  return pair;
}

// One voxel with the source's level-0 placement: enough for voxel-unit meshes
// and the overlap check, without reading anything.
Volume geometryOnly(const VolumeSource& source) {
  const SourceLevel& l = source.level(0);
  Volume v(glm::ivec3(1), source.type());
  v.setSpacing(l.spacing);
  v.setOrigin(l.origin);
  v.setDirection(l.direction);
  return v;
}

// A streamed source's value range for the view's defaults: its coarsest
// level read whole when that is small, else the voxel type's range.
Result<std::pair<double, double>> coarsestRange(VolumeSource& source, Volume& coarsest) {
  constexpr std::uint64_t kSmall = std::uint64_t(64) << 20;
  const int top = source.levelCount() - 1;
  if (source.level(top).voxelCount() * bytesPerVoxel(source.type()) <= kSmall) {
    auto v = source.readLevel(top, kSmall);
    if (!v) return v.error();
    coarsest = std::move(*v);
    return coarsest.valueRange();
  }
  switch (source.type()) {
    case VoxelType::U8:
      return std::pair{0.0, 255.0};
    case VoxelType::U16:
      return std::pair{0.0, 65535.0};
    case VoxelType::I16:
      return std::pair{-32768.0, 32767.0};
    case VoxelType::F32:
      break;
  }
  return std::pair{0.0, 1.0};
}

Result<LoadedScene> loadSceneData(const SceneInputOptions& o) {
  LoadedScene s;
  if (!o.demo.empty()) {
    if (!o.volume.empty() || !o.curved.empty() || !o.flat.empty())
      return badInput("--demo", "give either --demo or --volume/--curved/--flat, not both");
    auto phantom = makePhantom(o.demo);
    if (!phantom.ok()) return phantom.error();
    s.volume = std::move(phantom->volume);
    s.mesh = std::move(phantom->mesh);
    s.meta = phantom->meta;
    s.volumeName = s.curvedName = s.flatName = "demo " + o.demo;
    return s;
  }
  if (o.volume.empty() && o.needVolume)
    return badInput("--volume", "missing: give --demo NAME or --volume FILE");
  if (o.curved.empty()) return badInput("--curved", "missing: give the M_curv mesh");
  if (o.volume.empty() && o.meshUnits == "voxel")
    return badInput("--mesh-units", "voxel units need the volume: give --volume");
  if (o.meshUnits == "voxel" && o.meshSpace == "ras")
    return badInput("--mesh-space", "applies to physical coordinates, not to --mesh-units voxel");
  if (!o.volume.empty()) {
    auto vo = volumeOptions(o);
    if (!vo.ok()) return vo.error();
    const std::uint64_t budget = vo->maxMemoryBytes ? vo->maxMemoryBytes : defaultMemoryBudget();
    const bool chunked = !vo->raw && isChunkedSourcePath(o.volume);
    SourceOptions so;
    so.maxMemoryBytes = budget;
    so.cacheDir = vo->cacheDir;
    so.cacheDirBytes = vo->cacheDirBytes;
    if (o.lazyVolume && chunked) {
      auto source = openVolumeSource(o.volume, so);
      if (!source.ok()) return source.error();
      // Zarr stores stay lazy; a TIFF stack or raw file that fits is read
      // whole as before (check then reports its value range).
      const SourceLevel& l0 = (*source)->level(0);
      if ((*source)->format().find("zarr") != std::string::npos ||
          l0.voxelCount() * bytesPerVoxel((*source)->type()) > budget) {
        s.source = std::move(source).value();
        s.volume = geometryOnly(*s.source);
      }
    } else if (!o.streaming.empty() && o.streaming != "off" && !vo->raw &&
               (chunked || o.streaming == "on")) {
      auto source = openVolumeSource(o.volume, so);
      if (!source.ok()) return source.error();
      if (shouldStream(**source, o.streaming, budget)) {
        s.source = std::move(source).value();
        s.volume = geometryOnly(*s.source);
        auto range = coarsestRange(*s.source, s.coarsest);
        if (!range) return range.error();
        s.sourceRange = *range;
      }
    }
    if (!s.source) {
      auto volume = loadVolume(o.volume, *vo);
      if (!volume.ok()) return volume.error();
      s.volume = std::move(*volume);
    }
  }
  s.volumeName = o.volume;
  s.curvedName = o.curved;
  if (o.flat.empty() && !o.flatFromUV) {
    auto mesh = flattenOnLoad(o, s.volume, s.warnings);
    if (!mesh.ok()) return mesh.error();
    s.mesh = std::move(*mesh);
    s.flatName = o.curved + " (flattened)";
    return s;
  }
  MeshPairLoadOptions mo;
  if (!o.flat.empty()) mo.flatPath = o.flat;
  mo.flatFromUV = o.flatFromUV;
  auto mesh = loadMeshPair(o.curved, mo, &s.warnings);
  if (!mesh.ok()) return mesh.error();
  s.mesh = std::move(*mesh);
  toVolumeSpace(o, s.volume, s.mesh.curved);
  s.flatName = o.flat.empty() ? o.curved + " (UVs)" : o.flat;
  return s;
}

// The share of points inside the volume's extent (voxel boxes, level 0).
double insideFraction(const LoadedScene& s, const std::vector<glm::dvec3>& pts) {
  if (pts.empty()) return 1.0;
  const glm::dvec3 hi = glm::dvec3(sceneDims(s)) - 0.5;
  std::size_t n = 0;
  for (const glm::dvec3& p : pts) {
    const glm::dvec3 i = s.volume.physicalToIndex(p);
    n += glm::all(glm::greaterThanEqual(i, glm::dvec3(-0.5))) && glm::all(glm::lessThanEqual(i, hi));
  }
  return double(n) / double(pts.size());
}

}  // namespace

Placement meshPlacement(const SceneInputOptions& o, const LoadedScene& s) {
  const auto& pts = s.mesh.curved;
  Placement out;
  const double f = insideFraction(s, pts);
  out.inside = f;
  if (f >= 0.5) return out;
  struct Alternative {
    std::string flag;
    std::vector<glm::dvec3> pts;
  };
  std::vector<Alternative> alts;
  if (o.meshUnits == "physical") {
    Alternative mirrored{o.meshSpace == "lps" ? "--mesh-space ras" : "--mesh-space lps", pts};
    for (auto& p : mirrored.pts) p = glm::dvec3(-p.x, -p.y, p.z);
    alts.push_back(std::move(mirrored));
    Alternative voxel{"--mesh-units voxel", pts};
    for (auto& p : voxel.pts)
      p = s.volume.indexToPhysical(o.meshSpace == "ras" ? glm::dvec3(-p.x, -p.y, p.z) : p);
    alts.push_back(std::move(voxel));
  } else {
    Alternative physical{"--mesh-units physical", pts};
    for (auto& p : physical.pts) p = s.volume.physicalToIndex(p);
    alts.push_back(std::move(physical));
  }
  double best = f;
  for (const Alternative& a : alts) {
    const double g = insideFraction(s, a.pts);
    if (g >= 0.9 && g > best) {
      best = g;
      out.flag = a.flag;
      out.insideWithFlag = g;
    }
  }
  return out;
}

namespace {

// M_curv mostly or wholly outside the volume: which flag would place it
// (RAS written as LPS, or voxel indices read as mm, or the other way).
Result<void> checkPlacement(const SceneInputOptions& o, LoadedScene& s) {
  const Placement pl = meshPlacement(o, s);
  const double f = pl.inside;
  if (f >= 0.5) return {};
  std::string hint;
  if (!pl.flag.empty()) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "; with %s %.0f%% would be", pl.flag.c_str(),
                  100.0 * pl.insideWithFlag);
    hint = buf;
  }
  char buf[200];
  std::snprintf(buf, sizeof buf, "%.1f%% of M_curv's vertices lie inside the volume", 100.0 * f);
  if (f <= 0.0)
    return badInput(s.curvedName, "M_curv lies entirely outside the volume (" + o.volume + ")" +
                                      (hint.empty() ? " (check --mesh-units and --mesh-space)"
                                                    : hint));
  s.warnings.push_back(s.curvedName + ": only " + buf + hint);
  return {};
}

}  // namespace

Result<LoadedScene> loadScene(const SceneInputOptions& o) {
  auto s = loadSceneData(o);
  if (!s.ok()) return s.error();
  if (o.checkPlacement && o.demo.empty() && !o.volume.empty()) TV_TRY(checkPlacement(o, *s));
  if (!o.saveFlat.empty()) TV_TRY(writeMesh(o.saveFlat, s->mesh.flat, s->mesh.faces));
  return s;
}

bool shouldStream(const VolumeSource& source, const std::string& mode,
                  std::uint64_t memoryBudget) {
  if (mode == "on") return true;
  if (mode != "auto") return false;
  const std::uint64_t bytes = source.level(0).voxelCount() * bytesPerVoxel(source.type());
  const bool remote = source.name().rfind("http://", 0) == 0 || source.name().rfind("https://", 0) == 0;
  return remote || bytes > kWholeVolumeBytes || bytes > memoryBudget;
}

const Volume* sampledVolume(const LoadedScene& s) {
  const Volume& v = s.source ? s.coarsest : s.volume;
  return v.empty() ? nullptr : &v;
}

VoxelType sceneType(const LoadedScene& s) {
  return s.source ? s.source->type() : s.volume.type();
}

std::pair<double, double> sceneValueRange(const LoadedScene& s) {
  return s.source ? s.sourceRange : s.volume.valueRange();
}

glm::ivec3 sceneDims(const LoadedScene& s) {
  return s.source ? s.source->level(0).dims : s.volume.dims();
}

void sceneVoxelBox(const LoadedScene& s, glm::dvec3& lo, glm::dvec3& hi) {
  lo = glm::dvec3(std::numeric_limits<double>::infinity());
  hi = -lo;
  const glm::ivec3 d = sceneDims(s) - 1;
  for (int k = 0; k < 8; ++k) {
    const glm::dvec3 p = s.volume.indexToPhysical(
        glm::dvec3((k & 1) ? d.x : 0, (k & 2) ? d.y : 0, (k & 4) ? d.z : 0));
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
}

}  // namespace thinvol::app
