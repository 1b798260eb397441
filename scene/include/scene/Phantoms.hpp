// Built-in phantoms with ground truth (spec §6): deterministic volumes, the
// guiding surface M_curv with its exact (isometric or known) M_flat, and the
// truth mask in the `--fit` view of M_flat.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "scene/Image.hpp"
#include "scene/Mesh.hpp"
#include "scene/RenderParams.hpp"
#include "scene/Result.hpp"
#include "scene/Volume.hpp"

namespace thinvol {

// Suggested settings, written to meta.json.
struct PhantomMeta {
  double front = 1.0, back = 1.0;  // mm
  double tfMin = 0.0, tfMax = 255.0;
  double iso = 128.0;
  RenderMode mode = RenderMode::Dvr;  // the mode in which truth is best seen
  int fitWidth = 512;                 // truth.png width (height from the aspect)
  std::string description;
  // The sheet the phantom is built from (mm), for tests and meta.json: body
  // thickness, and the ink layer on the front face (0: the marks lie inside
  // the body, as the battery's defects do).
  double sheetThickness = 0.0;
  double inkThickness = 0.0;
};

struct Phantom {
  std::string name;
  Volume volume;
  MeshPair mesh;     // validated: M_flat in z = 0, CCW from +z
  ImageGray8 truth;  // fitWidth x fitHeight, 255 = ink/defect, 0 = none
  PhantomMeta meta;
};

std::vector<std::string> phantomNames();  // {"scroll", "papyrus", "dome", "battery"}

// Unknown name -> BadInput listing the known ones.
Result<Phantom> makePhantom(std::string_view name);

// volume.nrrd, curved.obj, flat.obj, truth.png, meta.json into dir (created).
Result<void> writePhantom(const Phantom& phantom, const std::filesystem::path& dir);

}  // namespace thinvol
