// The data options every data-taking subcommand shares (spec §4: --demo NAME
// or --volume/--curved/--flat, raw volume flags, mesh units, memory budget),
// and loading them into a Volume and a Shell.
#pragma once

#include <memory>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "scene/Phantoms.hpp"
#include "scene/Result.hpp"
#include "scene/Shell.hpp"
#include "scene/Volume.hpp"
#include "scene/VolumeSource.hpp"

namespace thinvol::app {

struct SceneInputOptions {
  std::string demo;
  std::string volume, curved, flat;
  bool flatFromUV = false;
  std::string meshUnits = "physical";
  std::string meshSpace = "lps";  // physical M_curv in LPS (spec §2) or RAS (x, y negated)
  // Raw volumes.
  std::vector<int> dims;
  std::string type;
  std::vector<double> spacing;
  std::uint64_t rawHeaderBytes = 0;
  bool bigEndian = false;
  std::string maxMemory;
  int level = 0;  // OME-Zarr: the level read
  std::string cacheDir, cacheDirSize;  // http(s) stores: the disk cache
  // M_curv alone (no --flat, no --flat-from-uv): flattened on load with
  // ARAP; --save-flat writes the M_flat in use (flattened or given).
  std::string saveFlat;
  // Not options: a command that needs no volume (export --format obj) clears
  // needVolume; quiet silences the flattening's progress.
  bool needVolume = true;
  bool quiet = false;
  // A command that can work from a chunked source without its voxels (check)
  // sets this: a store, TIFF stack or mapped raw file is then opened lazily
  // (LoadedScene::source) and scene.volume holds only its level-0 geometry.
  bool lazyVolume = false;
  // Commands that can stream a volume through the GPU brick pool (render,
  // desktop, xr) set this to --streaming's auto|on|off; empty: read whole.
  // A streamed volume is opened as LoadedScene::source, scene.volume holds
  // its level-0 geometry only.
  std::string streaming;
  // M_curv against the volume's box (after units and space): a warning
  // below half inside, an error when none is, each naming the flag that
  // would fix it. check reports the overlap itself and clears this.
  bool checkPlacement = true;
};

void addSceneInputOptions(CLI::App& cmd, SceneInputOptions& o);

struct LoadedScene {
  Volume volume;
  std::unique_ptr<VolumeSource> source;  // lazyVolume or streaming, and a chunked --volume
  // A streamed source's value range: its coarsest level's (read whole when
  // small), else the voxel type's.
  std::pair<double, double> sourceRange{0.0, 1.0};
  // A streamed source's coarsest level when it was read for that range
  // (at most 64 MiB), else empty: the transfer function's defaults sample it.
  Volume coarsest;
  MeshPair mesh;
  std::optional<PhantomMeta> meta;  // demo data only
  std::string volumeName, curvedName, flatName;
  std::vector<std::string> warnings;
};

// Loads the demo or the files; one Error on anything wrong. Without a volume
// (needVolume false and no --volume), scene.volume stays empty.
Result<LoadedScene> loadScene(const SceneInputOptions& o);

// How much of M_curv (its vertices) lies inside the volume's voxel box and,
// when less than half does, the flag that would place at least 90 % of it
// (RAS written as LPS: --mesh-space; voxel indices read as mm or the other
// way: --mesh-units), if one does.
struct Placement {
  double inside = 1.0;        // share of the vertices inside
  std::string flag;           // "" or e.g. "--mesh-space ras"
  double insideWithFlag = 0;  // the share with that flag
};
Placement meshPlacement(const SceneInputOptions& o, const LoadedScene& s);

// Whether openVolumeSource's source is streamed rather than read whole:
// mode "on"; "auto" for a remote store or a level 0 above
// kWholeVolumeBytes or the memory budget; never with "off".
bool shouldStream(const VolumeSource& source, const std::string& mode,
                  std::uint64_t memoryBudget);
constexpr std::uint64_t kWholeVolumeBytes = std::uint64_t(1) << 30;

// The scene's value range and dimensions, streamed or in core (a streamed
// scene's volume has level 0's placement and spacing, not its dims).
std::pair<double, double> sceneValueRange(const LoadedScene& s);
VoxelType sceneType(const LoadedScene& s);
// The voxels in memory: the volume, or a streamed source's coarsest level
// (nullptr when neither is at hand).
const Volume* sampledVolume(const LoadedScene& s);
glm::ivec3 sceneDims(const LoadedScene& s);
// The physical bounds of the corners of the voxel-centre box.
void sceneVoxelBox(const LoadedScene& s, glm::dvec3& lo, glm::dvec3& hi);

}  // namespace thinvol::app
