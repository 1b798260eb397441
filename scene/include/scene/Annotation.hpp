// Orientation you can trust (`--annotate`): what the thin view's picture
// directions are in the patient's / specimen's space, and how long a pixel
// is. At the image centre's M_flat fragment, the interpolated frame C_p maps
// the screen's right and up (directions on M_flat) to directions on M_curv
// in LPS; each edge of the picture is labelled with the axes that direction
// mostly runs along (L/R, P/A, S/I: +x is left, +y posterior, +z superior;
// two letters when a second axis carries at least half as much, e.g. "LA").
// The scale bar is a round length (1, 2 or 5 × 10^k mm) of about a fifth
// of the picture's width, measured on M_flat at the centre (M_flat is in
// mm; where the flattening stretches, M_curv's length differs by that
// stretch). Drawn into the image with stb_easy_font, white on a dark
// outline.
#pragma once

#include <memory>
#include <string>

#include "scene/Camera.hpp"
#include "scene/Image.hpp"
#include "scene/Shell.hpp"

namespace thinvol {

struct ViewAnnotation {
  bool valid = false;  // the centre pixel meets M_flat (else nothing is drawn)
  std::string right, left, up, down;  // the edges' labels
  double mmPerPixel = 0.0;            // on M_flat at the centre, horizontally
  double barMm = 0.0;                 // the scale bar's length
  int barPixels = 0;
};

// The labels of a direction in LPS ("L", "RA", ...).
std::string orientationLabel(const glm::dvec3& lps);

ViewAnnotation annotateThinView(const Shell& shell, const Camera& camera);

class TriangleBvh;

// The same for a window whose camera moves: M_flat's search tree built once
// (M_flat does not change while editing; the frames are read at each call).
class ThinViewAnnotator {
 public:
  explicit ThinViewAnnotator(const Shell& shell);
  ~ThinViewAnnotator();
  ThinViewAnnotator(const ThinViewAnnotator&) = delete;
  ThinViewAnnotator& operator=(const ThinViewAnnotator&) = delete;
  ViewAnnotation at(const Camera& camera) const;

 private:
  const Shell& shell_;
  std::unique_ptr<TriangleBvh> bvh_;
};

// The four labels at the middle of the picture's edges and the scale bar
// at the bottom left with its length to its right; text scale 1 below 400 pixels of
// width, else 2.
void drawAnnotation(ImageRGBA& image, const ViewAnnotation& a);

}  // namespace thinvol
