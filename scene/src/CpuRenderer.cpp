// The CPU reference renderer: per pixel, the same steps as the GPU passes,
// in double precision. Rows are shared among threads.
#include "scene/CpuRenderer.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "RayMarch.hpp"
#include "TriangleBvh.hpp"

namespace thinvol {

namespace {

// Runs shadeRow(y, stats) for every row on a few threads, merging the stats.
void forEachRow(int height, const CpuRenderOptions& options, CpuRenderStats* total,
                const std::function<void(int, CpuRenderStats&)>& shadeRow) {
  int threads = options.threads;
  int n = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  n = std::max(1, std::min(n, height));
  std::atomic<int> next{0}, done{0};
  std::mutex mutex;
  auto worker = [&]() {
    CpuRenderStats local;
    for (int y = next++; y < height; y = next++) {
      shadeRow(y, local);
      int finished = ++done;
      if (options.progress) {
        std::lock_guard<std::mutex> lock(mutex);
        options.progress(double(finished) / height);
      }
    }
    if (total) {
      std::lock_guard<std::mutex> lock(mutex);
      total->raysHit += local.raysHit;
      total->samples += local.samples;
      total->nonFinite += local.nonFinite;
      total->fallbacks += local.fallbacks;
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < n; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

// Never let a NaN reach an image: count it and write transparent black.
glm::vec4 finiteOrZero(const glm::dvec4& c, CpuRenderStats& stats) {
  if (std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b) && std::isfinite(c.a))
    return glm::vec4(glm::clamp(c, glm::dvec4(0.0), glm::dvec4(1.0)));
  ++stats.nonFinite;
  return glm::vec4(0.0f);
}

// The shell's per-vertex overlay at a fragment, over the rendered colour.
glm::dvec4 withOverlay(const Shell& shell, const Face& f, const glm::dvec3& w,
                       const glm::dvec4& c) {
  if (shell.overlay.empty()) return c;
  glm::dvec4 o = w.x * glm::dvec4(shell.overlay[f[0]]) + w.y * glm::dvec4(shell.overlay[f[1]]) +
                 w.z * glm::dvec4(shell.overlay[f[2]]);
  return o + (1.0 - o.a) * c;
}

// The classical view's wireframe (shaders/classical_surface.frag's
// kWireHalfWidthPx, kWireColor): a pixel whose centre lies within this many
// pixels of an edge of the hit triangle, projected, takes this colour.
constexpr double kWireHalfWidthPx = 0.75;
const glm::dvec3 kWireColor(0.1, 0.1, 0.1);

// Distance (pixels) from p to the line through a and b; far for a point edge.
double lineDistance(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b) {
  const glm::dvec2 e = b - a;
  const double l = glm::length(e);
  return l > 0.0 ? std::abs(e.x * (p.y - a.y) - e.y * (p.x - a.x)) / l : 1e30;
}

bool onWire(const Camera& camera, const MeshPair& mesh, const Face& f, int x, int y) {
  glm::dvec2 c[3];
  for (int k = 0; k < 3; ++k) {
    c[k] = camera.project(mesh.curved[f[k]]);
    if (!std::isfinite(c[k].x) || !std::isfinite(c[k].y)) return false;  // behind the eye
  }
  const glm::dvec2 p(x + 0.5, y + 0.5);
  const double d = std::min(
      {lineDistance(p, c[0], c[1]), lineDistance(p, c[1], c[2]), lineDistance(p, c[2], c[0])});
  return d <= kWireHalfWidthPx;
}

}  // namespace

ImageRGBA renderThinCpu(const Volume& volume, const Shell& shell, const Camera& camera,
                        const RenderParams& params, const CpuRenderOptions& options,
                        CpuRenderStats* stats) {
  ImageRGBA image(camera.width, camera.height);
  // M_flat is the proxy geometry: the view ray's hit on it gives the fragment
  // (face and barycentrics), as rasterising M_flat does on the GPU.
  TriangleBvh proxy(shell.mesh.flat, shell.mesh.faces);
  const PreintegrationTable table = preintegrationFor(volume, params);
  forEachRow(camera.height, options, stats, [&](int y, CpuRenderStats& st) {
    for (int x = 0; x < camera.width; ++x) {
      Ray ray = camera.pixelRay(x, y);
      TriangleHit hit;
      if (!proxy.intersect(ray, 0.0, std::numeric_limits<double>::infinity(), hit)) continue;
      ++st.raysHit;
      const Face& f = shell.mesh.faces[hit.face];
      const glm::dvec3& w = hit.bary;
      glm::dvec3 p = w.x * shell.mesh.curved[f[0]] + w.y * shell.mesh.curved[f[1]] +
                     w.z * shell.mesh.curved[f[2]];
      glm::dvec3 fn =
          faceNormal(shell.mesh.curved[f[0]], shell.mesh.curved[f[1]], shell.mesh.curved[f[2]]);
      Frame cp = interpolateFrame(shell.frames[f[0]], shell.frames[f[1]], shell.frames[f[2]], w, fn,
                                  &st.fallbacks, shell.tolerances);
      // Eq. (7): r̄ is the view direction in M_flat's (= world) basis; r = C_p r̄.
      glm::dvec3 r = glm::normalize(transformRay(cp, ray.direction));
      double front = w.x * shell.front[f[0]] + w.y * shell.front[f[1]] + w.z * shell.front[f[2]];
      double back = w.x * shell.back[f[0]] + w.y * shell.back[f[1]] + w.z * shell.back[f[2]];
      double offset = shell.offset.empty() ? 0.0
                                           : w.x * shell.offset[f[0]] + w.y * shell.offset[f[1]] +
                                                 w.z * shell.offset[f[2]];
      if (params.constantThickness) {
        const double k = constantThicknessScale(glm::dot(r, cp.n));
        front *= k;
        back *= k;
        offset *= k;
      }
      // Eq. (8) with ℓ⁻ = offset - front, ℓ⁺ = offset + back (spec §2): the
      // segment [-front, back] around the offset point p + offset r, clipped
      // to the volume.
      SegmentRay seg = makeSegmentRay(volume, p + offset * r, r);
      seg.front = std::max(0.0, front);
      seg.back = std::max(0.0, back);
      double t0 = -seg.front, t1 = seg.back;
      if (!clipToVolume(volume, seg, t0, t1)) {
        image.at(x, y) = finiteOrZero(withOverlay(shell, f, w, glm::dvec4(0.0)), st);
        continue;
      }
      SegmentResult res = marchSegment(volume, params, seg, t0, t1, st.samples, &table);
      image.at(x, y) = finiteOrZero(withOverlay(shell, f, w, res.color), st);
    }
  });
  return image;
}

ImageRGBA renderClassicalCpu(const Volume& volume, const Shell* shell, const Camera& camera,
                             const RenderParams& params, const CpuRenderOptions& options,
                             CpuRenderStats* stats) {
  ImageRGBA image(camera.width, camera.height);
  std::unique_ptr<TriangleBvh> surface;
  if (shell && params.drawSurface)
    surface = std::make_unique<TriangleBvh>(shell->mesh.curved, shell->mesh.faces);
  const glm::dvec3 surfaceColor(0.85, 0.65, 0.25);
  const PreintegrationTable table = preintegrationFor(volume, params);
  forEachRow(camera.height, options, stats, [&](int y, CpuRenderStats& st) {
    for (int x = 0; x < camera.width; ++x) {
      Ray ray = camera.pixelRay(x, y);
      SegmentRay seg = makeSegmentRay(volume, ray.origin, ray.direction);
      double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
      if (!clipToVolume(volume, seg, t0, t1)) continue;
      if (params.crop && !clipToBox(params.crop->lo, params.crop->hi, seg, t0, t1)) continue;
      ++st.raysHit;
      // M_curv inside the (cropped) box ends the ray where it is hit: depth-
      // correct, as the GPU pass does with the depth buffer.
      TriangleHit hit;
      bool onSurface = surface && surface->intersect(ray, t0, t1, hit);
      double tEnd = onSurface ? hit.t : t1;
      SegmentResult res = marchSegment(volume, params, seg, t0, tEnd, st.samples, &table);
      glm::dvec4 c = res.color;
      if (onSurface && !res.opaque) {
        const Face& f = shell->mesh.faces[hit.face];
        glm::dvec3 n = faceNormal(shell->mesh.curved[f[0]], shell->mesh.curved[f[1]],
                                  shell->mesh.curved[f[2]]);
        glm::dvec3 s = surfaceColor * headlight(n, ray.direction);
        // The per-vertex overlay (selections) over the shaded surface, as in
        // the thin view, then the wireframe over both.
        if (!shell->overlay.empty()) {
          const glm::dvec3& w = hit.bary;
          const glm::dvec4 o = w.x * glm::dvec4(shell->overlay[f[0]]) +
                               w.y * glm::dvec4(shell->overlay[f[1]]) +
                               w.z * glm::dvec4(shell->overlay[f[2]]);
          s = glm::dvec3(o) + (1.0 - o.a) * s;
        }
        if (params.wireframe && onWire(camera, shell->mesh, f, x, y)) s = kWireColor;
        c += (1.0 - c.a) * glm::dvec4(s, 1.0);
      }
      image.at(x, y) = finiteOrZero(c, st);
    }
  });
  return image;
}

}  // namespace thinvol
