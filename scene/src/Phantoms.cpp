// Built-in phantoms (spec §6): dispatch by name and writing to files.
#include "scene/Phantoms.hpp"

#include <nlohmann/json.hpp>

#include "PhantomCommon.hpp"
#include "scene/AtomicFile.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol {

std::vector<std::string> phantomNames() {
  return {"scroll", "papyrus", "dome", "battery"};
}

Result<Phantom> makePhantom(std::string_view name) {
  if (name == "scroll") return phantom::makeScroll();
  if (name == "papyrus") return phantom::makePapyrus();
  if (name == "dome") return phantom::makeDome();
  if (name == "battery") return phantom::makeBattery();
  return badInput(std::string(name), "unknown phantom; known: scroll, papyrus, dome, battery");
}

Result<void> writePhantom(const Phantom& phantom, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return ioError(dir.string(), "cannot create folder: " + ec.message());
  TV_TRY(saveVolume(phantom.volume, dir / "volume.nrrd"));
  TV_TRY(writeMesh(dir / "curved.obj", phantom.mesh.curved, phantom.mesh.faces));
  TV_TRY(writeMesh(dir / "flat.obj", phantom.mesh.flat, phantom.mesh.faces));
  TV_TRY(writePng(dir / "truth.png", phantom.truth));

  const PhantomMeta& m = phantom.meta;
  auto vec3 = [](const auto& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
  nlohmann::json j = {
      {"name", phantom.name},
      {"description", m.description},
      {"front", m.front},
      {"back", m.back},
      {"tf_min", m.tfMin},
      {"tf_max", m.tfMax},
      {"iso", m.iso},
      {"mode", std::string(toString(m.mode))},
      {"fit_width", phantom.truth.width},
      {"fit_height", phantom.truth.height},
      {"sheet_thickness", m.sheetThickness},
      {"ink_thickness", m.inkThickness},
      {"volume",
       {{"dims", vec3(phantom.volume.dims())},
        {"spacing", vec3(phantom.volume.spacing())},
        {"origin", vec3(phantom.volume.origin())},
        {"type", std::string(toString(phantom.volume.type()))}}},
      {"mesh", {{"vertices", phantom.mesh.curved.size()}, {"faces", phantom.mesh.faces.size()}}},
  };
  std::string text = j.dump(2) + "\n";
  return writeBytesAtomically(dir / "meta.json", text.data(), text.size());
}

}  // namespace thinvol
