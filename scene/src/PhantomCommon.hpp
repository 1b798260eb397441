// Building blocks shared by the phantoms (spec §6): anti-aliased sheet
// profiles, the 2-D ink mask in flat coordinates (text through
// stb_easy_font, ellipses), the grid mesh of a parametric sheet S(u, v), the
// voxel fill and the truth raster in the `--fit` view.
//
// Every phantom is a parametric sheet S(u, v) whose flat coordinates (u, v)
// are known exactly: M_flat vertex = (u, v, 0), M_curv vertex = S(u, v). A
// voxel is classified by its sheet coordinates (u, v, w), w the signed
// distance along the normal ∂S/∂u × ∂S/∂v, so the ink that the thin view finds
// at flat point (u, v) is exactly the ink that truth.png shows there.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Image.hpp"
#include "scene/Mesh.hpp"
#include "scene/Phantoms.hpp"
#include "scene/Volume.hpp"

namespace thinvol::phantom {

// Amplitude of the faint hash noise added to every voxel (values [0, 6)).
inline constexpr double kNoise = 6.0;

inline double clamp01(double x) {
  return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
}

// Coverage of the interval [lo, hi] by a box filter `ramp` wide centred at x:
// a linear ramp one voxel wide at each end, so edges are anti-aliased and the
// 50 % level sits exactly on lo and hi.
inline double slab(double x, double lo, double hi, double ramp) {
  return clamp01(std::min(x - lo, hi - x) / ramp + 0.5);
}

struct Rect2 {
  glm::dvec2 lo{0.0}, hi{0.0};
  bool contains(glm::dvec2 p) const {
    return p.x >= lo.x && p.x < hi.x && p.y >= lo.y && p.y < hi.y;
  }
};

// Sheet material across its thickness: body |w| <= h/2, ink on the front face
// w in [h/2, h/2 + t] (spec: the front side is the side of M_curv's normal).
// The ink is two voxels thick: a thinner layer's trilinear peak depends on
// its sub-voxel position, which makes the rendered strokes' brightness (and
// so their thresholded outline) vary along the sheet.
struct SheetMaterial {
  double thickness = 2.5;     // h, mm
  double inkThickness = 2.0;  // t, mm
  double ramp = 1.0;          // one voxel, mm
  double bodyValue = 100.0;
  double inkValue = 240.0;

  double body(double w) const { return slab(w, -0.5 * thickness, 0.5 * thickness, ramp); }
  double ink(double w) const {
    return slab(w, 0.5 * thickness, 0.5 * thickness + inkThickness, ramp);
  }
  // Farthest |w| at which the sheet or its ink is non-zero.
  double reach() const { return 0.5 * thickness + inkThickness + ramp; }
};

// The ink (or defect) pattern in flat coordinates, kept twice: as exact
// shapes for truth.png and as a box-filtered coverage raster (filter one voxel
// wide) that the voxel fill samples bilinearly, so ink edges in the volume are
// soft and their 50 % level lies on the exact shape boundary.
class InkMask {
 public:
  // domain: the flat sheet; texel: raster resolution (mm); blur: filter width (mm).
  InkMask(const Rect2& domain, double texel, double blur);

  void addRect(const Rect2& r);
  void addEllipse(glm::dvec2 centre, glm::dvec2 semiAxes, double angle);

  // Lays out lines of capital text with stb_easy_font (1 font unit = scale mm,
  // strokes one unit wide, capitals 7 units tall), each line centred on
  // centre.x, the block centred on centre.y, reading left to right in +u and
  // top to bottom in -v (truth row 0 is max v, so it reads unmirrored).
  // lineGap: font units between lines. Returns the block's extent.
  Rect2 addText(const std::vector<std::string>& lines, double scale, double lineGap,
                glm::dvec2 centre);

  double coverage(glm::dvec2 p) const;  // soft, in [0, 1]
  bool inside(glm::dvec2 p) const;      // exact
  const Rect2& domain() const { return domain_; }

  // Spec §3 `--fit` framing of [lo, hi]: pixel (i, j) centre ->
  // x = lo.x + (i+1/2) w/W, y = hi.y - (j+1/2) h/H; 255 where inside().
  ImageGray8 truth(glm::dvec2 lo, glm::dvec2 hi, int width, int height) const;

 private:
  struct Ellipse {
    glm::dvec2 centre, semiAxes;
    double c, s;                          // cos / sin of the angle
    double implicit(glm::dvec2 p) const;  // < 1 inside
  };
  Rect2 domain_;
  double texel_, blur_;
  int nx_, ny_;
  std::vector<float> raster_;
  std::vector<Rect2> rects_;
  std::vector<Ellipse> ellipses_;
};

// The value of an inked sheet at flat (u, v), offset w along its normal:
// the body, plus the ink layer on the front face where the mask has ink,
// both faded by edge (the sheet's own border ramp).
inline double inkedSheetValue(const SheetMaterial& mat, const InkMask& ink, double u, double v,
                              double w, double edge) {
  double inkLayer = mat.ink(w);
  double m = inkLayer > 0.0 ? ink.coverage({u, v}) : 0.0;
  return edge * (mat.bodyValue * mat.body(w) + mat.inkValue * inkLayer * m);
}

// splitmix64: implementation-independent hashing for noise and layouts.
std::uint64_t hash64(std::uint64_t x);
inline double hash01(std::uint64_t x) {
  return double(hash64(x) >> 11) * 0x1.0p-53;
}

// n+1 samples a = s_0 < ... < s_n = b, uniform, step <= maxStep.
std::vector<double> uniformSamples(double a, double b, double maxStep);

// Grid mesh over us x vs (u fastest): flat (u, v, 0), curved S(u, v); each
// cell split into two triangles CCW in (u, v), so M_curv's normal is
// ∂S/∂u × ∂S/∂v.
MeshPair gridMesh(const std::vector<double>& us, const std::vector<double>& vs,
                  const std::function<glm::dvec3(double u, double v)>& surface);

// Fills a uint8 volume with value(physical position) plus faint hash noise
// in [0, noise), over a few threads (each voxel independent: deterministic).
void fillVolume(Volume& volume, const std::function<double(const glm::dvec3&)>& value, double noise,
                std::uint64_t seed);

// Suggested settings (meta.json) for a sheet with ink on its front face,
// rendered in dvr: front/back cover just the sheet and its ink, the window
// makes the body transparent and the ink opaque. noise: the fill's noise.
PhantomMeta inkSheetMeta(const SheetMaterial& mat, double noise);

// Validates the mesh pair, rasterises truth over M_flat's bounding box and
// updates the volume's statistics.
Phantom finishPhantom(std::string name, Volume volume, MeshPair mesh, const InkMask& ink,
                      PhantomMeta meta);

Phantom makeScroll();
Phantom makePapyrus();
Phantom makeDome();
Phantom makeBattery();

}  // namespace thinvol::phantom
