// Renderer's world-in-miniature (Frame::miniature): the per-size layers, the
// uniforms of the miniature's classical view and of the composite pass.
#include <cmath>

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
  composite_->setUniforms(u);
  ViewsUniforms v{};
  for (std::size_t i = 0; i < frame.views.size(); ++i)
    v.views[i] = viewUniform(frame.views[i], flatOrigin);
  composite_->setViews(v);
}

}  // namespace thinvol::gpu
