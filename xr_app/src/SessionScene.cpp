#include "SessionScene.hpp"

namespace thinvol::app {

Result<interaction::SessionInputs> sessionInputsFrom(const SceneInputOptions& o) {
  interaction::SessionInputs in;
  in.demo = o.demo;
  in.flatFromUV = o.flatFromUV;
  in.meshUnits = o.meshUnits;
  in.meshSpace = o.meshSpace;
  if (o.demo.empty()) {
    for (auto [name, slot] : {std::pair{&o.volume, &in.volume}, std::pair{&o.curved, &in.curved},
                              std::pair{&o.flat, &in.flat}}) {
      if (name->empty()) continue;
      auto f = interaction::describeInputFile(*name);
      if (!f.ok()) return f.error();
      *slot = *f;
    }
  }
  if (!o.dims.empty() || !o.type.empty()) {
    interaction::SessionRawVolume raw;
    raw.dims = o.dims;
    raw.type = o.type;
    raw.spacing = o.spacing;
    raw.headerBytes = o.rawHeaderBytes;
    raw.bigEndian = o.bigEndian;
    in.raw = raw;
  }
  return in;
}

SceneInputOptions sceneInputsFrom(const interaction::SessionInputs& in) {
  SceneInputOptions o;
  o.demo = in.demo;
  if (in.volume) o.volume = in.volume->path;
  if (in.curved) o.curved = in.curved->path;
  if (in.flat) o.flat = in.flat->path;
  o.flatFromUV = in.flatFromUV;
  o.meshUnits = in.meshUnits;
  o.meshSpace = in.meshSpace;
  if (in.raw) {
    o.dims = in.raw->dims;
    o.type = in.raw->type;
    o.spacing = in.raw->spacing;
    o.rawHeaderBytes = in.raw->headerBytes;
    o.bigEndian = in.raw->bigEndian;
  }
  return o;
}

Result<OpenedSession> openSession(const std::filesystem::path& dir,
                                  const SceneInputOptions& runtime) {
  auto data = interaction::loadSession(dir);
  if (!data.ok()) return data.error();
  SceneInputOptions o = sceneInputsFrom(data->settings.inputs);
  o.maxMemory = runtime.maxMemory;
  o.saveFlat = runtime.saveFlat;
  o.quiet = runtime.quiet;
  o.streaming = runtime.streaming;
  o.level = runtime.level;
  auto scene = loadScene(o);
  if (!scene.ok()) return scene.error();
  auto shell = interaction::restoreShell(*data, std::move(scene->mesh), dir.string());
  if (!shell.ok()) return shell.error();
  // resolveView frames the view on M_flat: keep a copy of it in the scene.
  scene->mesh = MeshPair{};
  scene->mesh.flat = shell->mesh.flat;
  OpenedSession s{std::move(*data), std::move(*scene), std::move(*shell)};
  // The shell owns the geometry now; do not keep two copies of it.
  s.data.curved = {};
  s.data.front = {};
  s.data.back = {};
  s.data.faces = {};
  return s;
}

}  // namespace thinvol::app
