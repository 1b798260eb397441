// The data options every data-taking subcommand shares (spec §4: --demo NAME
// or --volume/--curved/--flat, raw volume flags, mesh units, memory budget),
// and loading them into a Volume and a Shell.
#pragma once

#include <memory>
#include <optional>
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
  // Raw volumes.
  std::vector<int> dims;
  std::string type;
  std::vector<double> spacing;
  std::uint64_t rawHeaderBytes = 0;
  bool bigEndian = false;
  std::string maxMemory;
  int level = 0;  // OME-Zarr: the level read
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
};

void addSceneInputOptions(CLI::App& cmd, SceneInputOptions& o);

struct LoadedScene {
  Volume volume;
  std::unique_ptr<VolumeSource> source;  // lazyVolume and a chunked --volume
  MeshPair mesh;
  std::optional<PhantomMeta> meta;  // demo data only
  std::string volumeName, curvedName, flatName;
  std::vector<std::string> warnings;
};

// Loads the demo or the files; one Error on anything wrong. Without a volume
// (needVolume false and no --volume), scene.volume stays empty.
Result<LoadedScene> loadScene(const SceneInputOptions& o);

}  // namespace thinvol::app
