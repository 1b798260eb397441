// The world-in-miniature's composite on the CPU (MiniatureTest's
// reference): what each pixel's ray meets in double precision (the panel's
// plane, the volume box ∩ the crop box, the pedestal, the outline's
// distance), ordered along the ray and composited from the separate renders.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "renderer/Renderer.hpp"
#include "scene/Camera.hpp"
#include "scene/Image.hpp"
#include "scene/Volume.hpp"

namespace thinvol::gpu::minitest {

constexpr double kFar = 1e300;

// Slab test of o + t d against [lo, hi]: entry t0 (> 0 required), the entry axis.
inline bool slab(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo,
                 const glm::dvec3& hi, double& t0, int& axis) {
  t0 = -kFar;
  double t1 = kFar;
  axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-30) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    const double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (std::min(ta, tb) > t0) {
      t0 = std::min(ta, tb);
      axis = a;
    }
    t1 = std::min(t1, std::max(ta, tb));
  }
  return t1 > std::max(t0, 0.0);
}

inline glm::vec4 over(const glm::vec4& front, const glm::vec4& back) {
  return front + (1.0f - front.a) * back;
}

// What one pixel's ray meets, in double on the CPU: tBox is the entry of
// the volume box ∩ the crop box (kFar: missed); outlinePx the distance
// (pixels at the entry) from the entry point into the outline's box (the
// crop box if any, else the volume box) to the nearest edge of the face
// entered (kFar: missed, or the ray starts inside).
struct PixelPieces {
  double tPanel = kFar, tBox = kFar, tPedestal = kFar, tOutline = kFar, outlinePx = kFar;
  bool pedestal = false;
  glm::dvec3 pedestalNormal{0.0};
};

// The distance from q on the face of `axis` of [lo, hi] to its nearest edge,
// scaled per axis by unit.
inline double edgeDistance(const glm::dvec3& q, const glm::dvec3& lo, const glm::dvec3& hi,
                           int axis, const glm::dvec3& unit) {
  double d = kFar;
  for (int a = 0; a < 3; ++a)
    if (a != axis) d = std::min(d, std::min(q[a] - lo[a], hi[a] - q[a]) * unit[a]);
  return d;
}

// One pixel's width (world mm) at distance t along a ray of the camera.
inline double pixelWidth(const Camera& cam, double t) {
  if (cam.kind == Camera::Kind::Orthographic) return cam.orthoWidth / cam.width;
  const FrustumTangents f = cam.frustum();
  return t * (f.right - f.left) / cam.width;
}

inline PixelPieces pieces(const Camera& cam, int i, int j, const Volume& v, const Miniature& m) {
  PixelPieces p;
  const Ray r = cam.pixelRay(i, j);
  if (std::abs(r.direction.z) > 1e-30) p.tPanel = std::max(0.0, -r.origin.z / r.direction.z);
  const glm::dmat4 inv = glm::inverse(m.worldFromVolume);
  const glm::dvec3 oV(inv * glm::dvec4(r.origin, 1.0)), dV(glm::dmat3(inv) * r.direction);
  const glm::dmat3 indexFromPhysical = glm::inverse(v.indexToPhysicalLinear());
  const glm::dvec3 oI = indexFromPhysical * (oV - v.origin()), dI = indexFromPhysical * dV;
  double t0;
  int axis;
  const glm::dvec3 dimsHi(v.dims() - 1);
  const bool inBox = slab(oI, dI, glm::dvec3(0.0), dimsHi, t0, axis);
  const double tBox = t0;
  const int boxAxis = axis;
  const double worldPerVolume = glm::length(glm::dvec3(m.worldFromVolume[0]));
  if (m.params.crop) {
    const Box& c = *m.params.crop;
    if (slab(oV, dV, c.lo, c.hi, t0, axis)) {
      if (inBox) p.tBox = std::max({tBox, t0, 0.0});
      if (axis >= 0 && t0 > 0.0) {
        p.tOutline = t0;
        p.outlinePx = edgeDistance(oV + t0 * dV, c.lo, c.hi, axis, glm::dvec3(1.0)) *
                      worldPerVolume / pixelWidth(cam, t0);
      }
    }
  } else if (inBox) {
    p.tBox = std::max(tBox, 0.0);
    if (boxAxis >= 0 && tBox > 0.0) {
      const glm::dmat3 physicalFromIndex = v.indexToPhysicalLinear();
      const glm::dvec3 spacing(glm::length(physicalFromIndex[0]), glm::length(physicalFromIndex[1]),
                               glm::length(physicalFromIndex[2]));
      p.tOutline = tBox;
      p.outlinePx = edgeDistance(oI + tBox * dI, glm::dvec3(0.0), dimsHi, boxAxis, spacing) *
                    worldPerVolume / pixelWidth(cam, tBox);
    }
  }
  if (m.pedestal && slab(oV, dV, m.pedestal->lo, m.pedestal->hi, t0, axis) && axis >= 0 &&
      t0 > 0.0) {
    p.pedestal = true;
    p.tPedestal = t0;
    p.pedestalNormal[axis] = dV[axis] > 0.0 ? -1.0 : 1.0;
  }
  return p;
}

// The composite on the CPU from the two separate renders; the outline (if
// m.outline) where its distance is under 0.75 px.
inline ImageRGBA cpuComposite(const Camera& cam, const Volume& v, const Miniature& m,
                              const ImageRGBA& thin, const ImageRGBA& mini) {
  ImageRGBA out(cam.width, cam.height);
  for (int j = 0; j < cam.height; ++j)
    for (int i = 0; i < cam.width; ++i) {
      const PixelPieces p = pieces(cam, i, j, v, m);
      std::vector<std::pair<double, glm::vec4>> items;
      if (thin.at(i, j).a > 0.0f) items.push_back({p.tPanel, thin.at(i, j)});
      if (m.outline && p.outlinePx < 0.75) items.push_back({p.tOutline, kMiniatureOutlineColor});
      if (mini.at(i, j).a > 0.0f) items.push_back({p.tBox, mini.at(i, j)});
      if (p.pedestal)
        items.push_back({p.tPedestal, glm::vec4(glm::vec3(pedestalColor(p.pedestalNormal)), 1.0f)});
      std::stable_sort(items.begin(), items.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      glm::vec4 acc(0.0f);
      for (const auto& it : items) acc = over(acc, it.second);
      out.at(i, j) = acc;
    }
  return out;
}

inline double maxAbs(const glm::vec4& a, const glm::vec4& b) {
  const glm::vec4 d = glm::abs(a - b);
  return 255.0 * double(std::max(std::max(d.r, d.g), std::max(d.b, d.a)));
}

inline int countCovered(const ImageRGBA& img) {
  return int(std::count_if(img.pixels.begin(), img.pixels.end(),
                           [](const glm::vec4& c) { return c.a > 0.0f; }));
}

}  // namespace thinvol::gpu::minitest
