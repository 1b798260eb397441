// Renderer's world-in-miniature (Frame::miniature): the per-size layers, the
// uniforms of the miniature's classical view and of the composite pass.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <span>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "CompositePass.hpp"
#include "ViewUniforms.hpp"
#include "renderer/Renderer.hpp"

namespace thinvol::gpu {

namespace {

// The pedestal's light (volume coordinates, from above and the front-right
// when the volume's z is up) and its grey.
const glm::dvec3 kPedestalLight = glm::normalize(glm::dvec3(0.3, -0.5, 1.0));
constexpr double kPedestalGrey = 0.6, kPedestalAmbient = 0.35;

}  // namespace

bool isSimilarity(const glm::dmat4& T) {
  const glm::dmat3 m(T);
  const double s2 = glm::dot(m[0], m[0]);
  if (!(s2 > 0.0) || !std::isfinite(s2)) return false;
  // The last row (a product of inverses leaves rounding there).
  const double s = std::sqrt(s2);
  if (std::abs(T[0][3]) > 1e-9 / s || std::abs(T[1][3]) > 1e-9 / s ||
      std::abs(T[2][3]) > 1e-9 / s || std::abs(T[3][3] - 1.0) > 1e-9)
    return false;
  const double tol = 1e-6 * s2;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(glm::dot(m[a], m[a]) - s2) > tol) return false;
    if (std::abs(glm::dot(m[a], m[(a + 1) % 3])) > tol) return false;
  }
  return glm::determinant(m) > 0.0;
}

glm::dvec3 pedestalColor(const glm::dvec3& normal) {
  const double lambert = std::max(0.0, glm::dot(normal, kPedestalLight));
  return glm::dvec3(kPedestalGrey * (kPedestalAmbient + (1.0 - kPedestalAmbient) * lambert));
}

Result<void> Renderer::ensureMiniatureLayers(const Frame& frame) {
  // The composite pass is made by the first frame with a miniature: a
  // renderer that never draws one does not create it.
  if (!composite_)
    composite_ = std::make_unique<CompositePass>(*device_, *allocator_, thin_->viewsBuffer());
  // ensureTarget dropped the layers if the size changed.
  for (std::optional<OffscreenTarget>* layer : {&thinLayer_, &miniLayer_}) {
    if (*layer) continue;
    auto t = OffscreenTarget::create(*device_, *allocator_, target_->width(), target_->height(),
                                     int(frame.views.size()), false);
    if (!t) return t.error();
    *layer = std::move(*t);
  }
  return {};
}

namespace {

using Corners = std::array<glm::dvec3, 8>;

Corners boxCorners(const glm::dvec3& lo, const glm::dvec3& hi) {
  Corners c;
  for (int k = 0; k < 8; ++k)
    c[std::size_t(k)] =
        glm::dvec3((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
  return c;
}

VkRect2D unite(const VkRect2D& a, const VkRect2D& b) {
  if (a.extent.width == 0) return b;
  if (b.extent.width == 0) return a;
  const int x0 = std::min(a.offset.x, b.offset.x), y0 = std::min(a.offset.y, b.offset.y);
  const int x1 = std::max(a.offset.x + int(a.extent.width), b.offset.x + int(b.extent.width));
  const int y1 = std::max(a.offset.y + int(a.extent.height), b.offset.y + int(b.extent.height));
  return VkRect2D{{x0, y0}, {std::uint32_t(x1 - x0), std::uint32_t(y1 - y0)}};
}

glm::vec4 rectUniform(const VkRect2D& a) {
  return a.extent.width == 0 ? glm::vec4(0.0f)
                             : glm::vec4(float(a.offset.x), float(a.offset.y),
                                         float(a.offset.x + std::int32_t(a.extent.width)),
                                         float(a.offset.y + std::int32_t(a.extent.height)));
}

// The pixels whose centres' rays can meet every one of the boxes (corners
// in volume coordinates, placed by the miniature) in some view: the union
// over views of the intersection over boxes of the bounds of the projected
// corners, one pixel wider. A corner at or behind an eye: the whole image.
VkRect2D screenArea(const Frame& frame, std::span<const Corners> boxes) {
  const Miniature& m = *frame.miniature;
  const int W = frame.views.front().width, H = frame.views.front().height;
  const VkRect2D whole{{0, 0}, {std::uint32_t(W), std::uint32_t(H)}};
  double x0 = W, y0 = H, x1 = 0.0, y1 = 0.0;  // the union over views
  for (const Camera& c : frame.views) {
    double vx0 = -1.0, vy0 = -1.0, vx1 = W + 1.0, vy1 = H + 1.0;  // the intersection over boxes
    const bool perspective = c.kind == Camera::Kind::Perspective;
    for (const Corners& box : boxes) {
      Corners world;
      for (std::size_t k = 0; k < box.size(); ++k)
        world[k] = glm::dvec3(m.worldFromVolume * glm::dvec4(box[k], 1.0));
      // Wholly behind the eye's plane: no pixel ray (forward component > 0)
      // reaches it, the box is not in this view (a user turned away).
      if (perspective && std::all_of(world.begin(), world.end(), [&](const glm::dvec3& w) {
            return glm::dot(w - c.eye, c.forward()) <= 0.0;
          })) {
        vx1 = -2.0;  // empty: the intersection over boxes is empty too
        break;
      }
      glm::dvec2 lo(1e300), hi(-1e300);
      for (const glm::dvec3& w : world) {
        const glm::dvec2 q = c.project(w);
        if (!std::isfinite(q.x) || !std::isfinite(q.y)) return whole;
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
      }
      vx0 = std::max(vx0, lo.x);
      vy0 = std::max(vy0, lo.y);
      vx1 = std::min(vx1, hi.x);
      vy1 = std::min(vy1, hi.y);
    }
    if (vx1 < vx0 || vy1 < vy0) continue;  // not in this view
    x0 = std::min(x0, vx0);
    y0 = std::min(y0, vy0);
    x1 = std::max(x1, vx1);
    y1 = std::max(y1, vy1);
  }
  const int ix0 = std::clamp(int(std::floor(x0)) - 1, 0, W);
  const int iy0 = std::clamp(int(std::floor(y0)) - 1, 0, H);
  const int ix1 = std::clamp(int(std::ceil(x1)) + 1, 0, W);
  const int iy1 = std::clamp(int(std::ceil(y1)) + 1, 0, H);
  if (ix1 <= ix0 || iy1 <= iy0) return VkRect2D{{0, 0}, {0, 0}};  // off screen
  return VkRect2D{{ix0, iy0}, {std::uint32_t(ix1 - ix0), std::uint32_t(iy1 - iy0)}};
}

}  // namespace

void Renderer::setMiniatureAreas(const Frame& frame) {
  const Miniature& m = *frame.miniature;
  const glm::dmat3 physicalFromIndex = glm::inverse(indexFromPhysical_);
  std::vector<Corners> boxes(1);
  for (int k = 0; k < 8; ++k) {
    const glm::dvec3 idx((k & 1) ? dims_.x - 1 : 0, (k & 2) ? dims_.y - 1 : 0,
                         (k & 4) ? dims_.z - 1 : 0);
    boxes[0][std::size_t(k)] = origin_ + physicalFromIndex * idx;
  }
  if (m.params.crop) boxes.push_back(boxCorners(m.params.crop->lo, m.params.crop->hi));
  // The classical pass: the volume box (and the crop box).
  miniatureArea_ = screenArea(frame, boxes);
  // The composite: that, the outline (it frames the crop box, which may
  // reach out of the volume box) and the pedestal.
  miniatureScreen_ = miniatureArea_;
  if (m.params.crop && m.outline)
    miniatureScreen_ = unite(miniatureScreen_, screenArea(frame, {&boxes[1], 1}));
  if (m.pedestal) {
    const Corners p = boxCorners(m.pedestal->lo, m.pedestal->hi);
    miniatureScreen_ = unite(miniatureScreen_, screenArea(frame, {&p, 1}));
  }
}

void Renderer::setMiniatureUniforms(const Frame& frame) {
  const Miniature& m = *frame.miniature;
  const glm::dmat4 volumeFromWorld = glm::inverse(m.worldFromVolume);
  // The classical view at the views mapped into volume coordinates: the same
  // pixel rays, so its pixels line up with the thin layer's.
  Frame mini{FrameKind::Classical, {}, m.params, frame.multiview};
  // Both passes read the volume's one pre-integration table: a miniature
  // whose table would differ from the thin view's marches without one.
  const auto preintegrated = [](const RenderParams& p) {
    return p.mode == RenderMode::Dvr && p.preintegrated;
  };
  const RenderParams& tp = frame.params;
  if (preintegrated(tp) && preintegrated(mini.params) &&
      (tp.tfMin != mini.params.tfMin || tp.tfMax != mini.params.tfMax ||
       tp.opacityScale != mini.params.opacityScale || tp.stepVoxels != mini.params.stepVoxels))
    mini.params.preintegrated = false;
  for (const Camera& c : frame.views) mini.views.push_back(c.transformed(volumeFromWorld));
  setClassicalUniforms(mini);

  // The composite's frame is the thin pass's: the world relative to M_flat's
  // box centre; volume positions relative to the volume centre (float precision).
  const glm::dvec3 flatOrigin = shell_->flatOrigin();
  const glm::dmat4 volumeFromFrame = glm::translate(glm::dmat4(1.0), -centre_) * volumeFromWorld *
                                     glm::translate(glm::dmat4(1.0), flatOrigin);
  glm::dmat4 indexFromVolume(indexFromPhysical_);
  indexFromVolume[3] = glm::dvec4(indexFromPhysical_ * (centre_ - origin_), 1.0);
  CompositeUniforms u{};
  u.indexFromFrame = glm::mat4(indexFromVolume * volumeFromFrame);
  u.volumeFromFrame = glm::mat4(volumeFromFrame);
  u.dims = glm::vec4(glm::vec3(dims_), 0.0f);
  const glm::dmat3 physicalFromIndex = glm::inverse(indexFromPhysical_);
  u.spacing =
      glm::vec4(float(glm::length(physicalFromIndex[0])), float(glm::length(physicalFromIndex[1])),
                float(glm::length(physicalFromIndex[2])),
                float(glm::length(glm::dvec3(m.worldFromVolume[0]))));
  if (m.params.crop) {
    u.cropLo = glm::vec4(glm::vec3(m.params.crop->lo - centre_), 0.0f);
    u.cropHi = glm::vec4(glm::vec3(m.params.crop->hi - centre_), 0.0f);
  }
  if (m.pedestal) {
    u.pedestalLo = glm::vec4(glm::vec3(m.pedestal->lo - centre_), 0.0f);
    u.pedestalHi = glm::vec4(glm::vec3(m.pedestal->hi - centre_), 0.0f);
  }
  u.light = glm::vec4(glm::vec3(kPedestalLight), float(kPedestalAmbient));
  u.pedestalColor = glm::vec4(glm::vec3(float(kPedestalGrey)), 1.0f);
  u.outlineColor = kMiniatureOutlineColor;
  u.flags = glm::ivec4(m.params.crop ? 1 : 0, m.pedestal ? 1 : 0, m.outline ? 1 : 0, 0);
  u.plane = glm::vec4(float(-flatOrigin.z), 0.0f, 0.0f, 0.0f);
  setMiniatureAreas(frame);
  u.miniArea = rectUniform(miniatureArea_);
  u.screenArea = rectUniform(miniatureScreen_);
  composite_->setUniforms(u);  // its views: the thin pass's (setThinUniforms)
}

}  // namespace thinvol::gpu
