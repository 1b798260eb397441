#include "XrBrushFeedback.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace thinvol::app {

XrBrushFeedback::XrBrushFeedback(Shell& shell) : shell_(shell) {
  if (shell_.overlay.empty()) shell_.overlay.assign(shell_.vertexCount(), glm::vec4(0.0f));
  base_ = shell_.overlay;
}

void XrBrushFeedback::setBase(std::uint32_t first, std::uint32_t count) {
  std::copy_n(shell_.overlay.begin() + first, count, base_.begin() + first);
}

double XrBrushFeedback::strengthFraction(double strength) {
  return std::clamp(strength / 10.0, 0.0, 1.0);
}

XrBrushFeedback::Range XrBrushFeedback::update(
    const interaction::BrushIndex& index, const std::optional<interaction::PointerRay>& pointer,
    const interaction::ToolSettings& tool, double pressure) {
  std::uint32_t lo = UINT32_MAX, hi = 0;
  auto touch = [&](std::uint32_t v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  for (std::uint32_t v : drawn_) {
    shell_.overlay[v] = base_[v];
    touch(v);
  }
  drawn_.clear();

  if (pointer && glm::length(pointer->direction) > 0.0) {
    const glm::dvec3 d = glm::normalize(pointer->direction);
    // A basis across the axis; the coloured portion starts at the panel's +x.
    glm::dvec3 e1 = glm::dvec3(1, 0, 0) - d * d.x;
    if (glm::length(e1) < 1e-6) e1 = glm::dvec3(0, 1, 0) - d * d.y;
    e1 = glm::normalize(e1);
    const glm::dvec3 e2 = glm::cross(d, e1);
    const double fraction = tool.tool == interaction::Tool::Smooth
                                ? 0.0
                                : strengthFraction(tool.strength * std::clamp(pressure, 0.0, 1.0));
    for (const auto& vw : index.evaluate(*pointer, tool.shape)) {
      // w = exp(-2 u^2): u = rho / r_a in [0, 1].
      const double u = std::sqrt(std::max(0.0, -std::log(vw.weight) / 2.0));
      const double t = std::clamp((u - 0.55) / 0.45, 0.0, 1.0);
      const float alpha = float(0.9 * t * t * (3.0 - 2.0 * t));  // fades inwards
      if (alpha <= 0.0f) continue;
      const glm::dvec3 rel = shell_.mesh.flat[vw.vertex] - pointer->origin;
      double angle = std::atan2(glm::dot(rel, e2), glm::dot(rel, e1));
      if (angle < 0.0) angle += 2.0 * std::numbers::pi;
      glm::vec4 c(alpha);  // white, premultiplied
      if (angle < fraction * 2.0 * std::numbers::pi)
        c = tool.sign > 0 ? glm::vec4(alpha, 0.0f, 0.0f, alpha)
                          : glm::vec4(0.0f, 0.0f, alpha, alpha);
      const glm::vec4& b = base_[vw.vertex];
      shell_.overlay[vw.vertex] = c + (1.0f - c.a) * b;  // over the base overlay
      drawn_.push_back(vw.vertex);
      touch(vw.vertex);
    }
  }
  if (lo > hi) return {};
  return {lo, hi - lo + 1};
}

}  // namespace thinvol::app
