// Surface-volume export: the thin view's fragments, sampled along the
// transformed orthogonal rays into N uint16 layers (see LayerExport.hpp).
#include "scene/LayerExport.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "TriangleBvh.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/VolumeIO.hpp"

namespace thinvol {

LayerValueMap LayerValueMap::forVolume(const Volume& volume) {
  LayerValueMap m;
  if (volume.type() == VoxelType::U8 || volume.type() == VoxelType::U16) return m;
  auto [lo, hi] = volume.valueRange();
  m.offset = lo;
  m.scale = hi > lo ? 65535.0 / (hi - lo) : 0.0;
  return m;
}

double LayerValueMap::apply(double v) const {
  if (!std::isfinite(v)) return 0.0;  // missing data, as outside the box
  return std::clamp((v - offset) * scale, 0.0, 65535.0);
}

Camera layerCamera(const Shell& shell, const LayerExportOptions& options) {
  CHECK(options.width > 0);
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  int h = options.height > 0 ? options.height : Camera::fitHeight(lo, hi, options.width);
  return Camera::fit(lo, hi, options.width, h);
}

namespace {

bool insideVoxelBox(const Volume& v, const glm::dvec3& index) {
  const glm::dvec3 hi = glm::dvec3(v.dims() - glm::ivec3(1));
  return index.x >= 0.0 && index.y >= 0.0 && index.z >= 0.0 && index.x <= hi.x && index.y <= hi.y &&
         index.z <= hi.z;
}

// Rows shared among a few threads; progress serialised.
void forRows(int height, int threads, const std::function<void(double)>& progress,
             const std::atomic<bool>* cancel, const std::function<void(int)>& row) {
  int n = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  n = std::max(1, std::min(n, height));
  std::atomic<int> next{0}, done{0};
  std::mutex mutex;
  auto worker = [&]() {
    for (int y = next++; y < height; y = next++) {
      if (cancel && cancel->load()) continue;
      row(y);
      int finished = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(mutex);
        progress(double(finished) / height);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < n; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

}  // namespace

SurfaceVolume sampleSurfaceVolume(const Volume& volume, const Shell& shell,
                                  const LayerExportOptions& options) {
  CHECK(options.layers >= 1);
  const Camera camera = layerCamera(shell, options);
  const int w = camera.width, h = camera.height, layers = options.layers;
  SurfaceVolume out;
  out.layers = Volume(glm::ivec3(w, h, layers), VoxelType::U16);
  out.layers.setSpacing(glm::dvec3(camera.orthoWidth / w, camera.orthoHeight / h, 1.0));
  out.mask = ImageGray8(w, h);
  out.map = LayerValueMap::forVolume(volume);
  // As the CPU thin view does: the view ray's hit on M_flat gives the
  // fragment, as rasterising M_flat does on the GPU.
  TriangleBvh proxy(shell.mesh.flat, shell.mesh.faces);
  const glm::dvec3 rbar(0.0, 0.0, -1.0);  // the orthogonal view ray, in M_flat's basis
  forRows(h, options.threads, options.progress, options.cancel, [&](int y) {
    for (int x = 0; x < w; ++x) {
      Ray ray = camera.pixelRay(x, y);
      TriangleHit hit;
      if (!proxy.intersect(ray, 0.0, std::numeric_limits<double>::infinity(), hit)) continue;
      out.mask.at(x, y) = 255;
      const Face& f = shell.mesh.faces[hit.face];
      const glm::dvec3& b = hit.bary;
      const auto& c = shell.mesh.curved;
      glm::dvec3 p = b.x * c[f[0]] + b.y * c[f[1]] + b.z * c[f[2]];
      glm::dvec3 fn = faceNormal(c[f[0]], c[f[1]], c[f[2]]);
      // Frame fallbacks are counted by the renderer; here they only decide C_p.
      Frame cp = interpolateFrame(shell.frames[f[0]], shell.frames[f[1]], shell.frames[f[2]], b, fn,
                                  nullptr, shell.tolerances);
      glm::dvec3 r = glm::normalize(transformRay(cp, rbar));
      double front = std::max(
          0.0, b.x * shell.front[f[0]] + b.y * shell.front[f[1]] + b.z * shell.front[f[2]]);
      double back =
          std::max(0.0, b.x * shell.back[f[0]] + b.y * shell.back[f[1]] + b.z * shell.back[f[2]]);
      const double offset =
          shell.offset.empty()
              ? 0.0
              : b.x * shell.offset[f[0]] + b.y * shell.offset[f[1]] + b.z * shell.offset[f[2]];
      for (int k = 0; k < layers; ++k) {
        glm::dvec3 q = p + (offset + layerOffset(k, layers, front, back)) * r;
        double value = 0.0;
        if (insideVoxelBox(volume, volume.physicalToIndex(q)))
          value = out.map.apply(volume.samplePhysical(q));
        out.layers.setVoxel(x, y, k, value);
      }
    }
  });
  out.layers.updateStatistics();
  return out;
}

namespace {

// A layer file name: the index zero-padded to at least two digits.
std::string layerName(int k, int digits) {
  std::string s = std::to_string(k);
  return std::string(std::size_t(std::max(0, digits - int(s.size()))), '0') + s + ".tif";
}

bool isLayerName(const std::string& name) {
  if (name.size() < 5 || name.substr(name.size() - 4) != ".tif") return false;
  return std::all_of(name.begin(), name.end() - 4,
                     [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); });
}

}  // namespace

void removeLayerFiles(const std::filesystem::path& folder) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
    if (entry.is_regular_file() && isLayerName(entry.path().filename().string()))
      std::filesystem::remove(entry.path(), ec);
}

Result<LayerExportFiles> exportSurfaceVolume(const Volume& volume, const Shell& shell,
                                             const RenderParams& params,
                                             const LayerExportOptions& options,
                                             const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  if (options.layers < 1) return badInput("--layers", "must be at least 1");
  if (options.width < 1) return badInput("--size", "must be at least 1 pixel wide");
  LayerExportFiles files;
  files.layerFolder = dir / "layers";
  files.render = dir / "render.png";
  files.mask = dir / "mask.png";
  std::error_code ec;
  fs::create_directories(files.layerFolder, ec);
  if (ec) return ioError(files.layerFolder.string(), "cannot create the folder: " + ec.message());
  // A previous, longer export would leave layers behind that tools would
  // read as part of this one: remove our own numbered files only.
  removeLayerFiles(files.layerFolder);

  SurfaceVolume sv = sampleSurfaceVolume(volume, shell, options);
  if (options.cancel && options.cancel->load())
    return Error{ErrorCode::Io, dir.string(), "interrupted"};
  files.width = sv.layers.dims().x;
  files.height = sv.layers.dims().y;
  files.layers = sv.layers.dims().z;
  // saveVolumeSlices writes slice_0000.tif...; each is renamed (atomically)
  // to the layout scroll tools expect.
  TV_TRY(saveVolumeSlices(sv.layers, files.layerFolder, SliceFormat::Tiff));
  const int digits = std::max(2, int(std::to_string(files.layers - 1).size()));
  const int sliceDigits = std::max(4, int(std::to_string(files.layers - 1).size()));
  for (int k = 0; k < files.layers; ++k) {
    std::string n = std::to_string(k);
    n.insert(0, std::size_t(std::max(0, sliceDigits - int(n.size()))), '0');
    fs::path from = files.layerFolder / ("slice_" + n + ".tif");
    fs::path to = files.layerFolder / layerName(k, digits);
    fs::rename(from, to, ec);
    if (ec) return ioError(to.string(), "cannot rename the layer: " + ec.message());
  }
  TV_TRY(writePng(files.mask, sv.mask));

  CpuRenderOptions ro;
  ro.threads = options.threads;
  ImageRGBA image = renderThinCpu(volume, shell, layerCamera(shell, options), params, ro);
  TV_TRY(writePng(files.render, image));
  return files;
}

}  // namespace thinvol
