#include "XrInteraction.hpp"

#include <algorithm>
#include <cmath>

#include "interaction/Pointer.hpp"

namespace thinvol::app {

using interaction::Tool;
using interaction::ToolSettings;

const std::vector<ToolSettings>& xrToolCycle() {
  static const std::vector<ToolSettings> cycle = [] {
    std::vector<ToolSettings> c;
    for (Tool t : {Tool::Both, Tool::Front, Tool::Back, Tool::Vertex})
      for (int sign : {+1, -1}) {
        ToolSettings s;
        s.tool = t;
        s.sign = sign;
        c.push_back(s);
      }
    ToolSettings smooth;
    smooth.tool = Tool::Smooth;
    c.push_back(smooth);
    for (int sign : {+1, -1}) {  // the slab offset, deeper / shallower
      ToolSettings s;
      s.tool = Tool::Offset;
      s.sign = sign;
      c.push_back(s);
    }
    return c;
  }();
  return cycle;
}

XrInteraction::XrInteraction(Shell& shell, const interaction::BrushIndex& index,
                             const ToolSettings& start, const glm::dmat4& T_local_flat)
    : shell_(shell),
      index_(index),
      tool_(start),
      T_local_flat_(T_local_flat),
      initial_(T_local_flat),
      selection_(shell) {
  setTool(start);
}

void XrInteraction::setSelectMode(bool on) {
  if (on == selectMode_) return;
  if (on) finishStroke();
  if (!on) selection_.endDrag();
  selectMode_ = on;
}

void XrInteraction::setTool(const ToolSettings& t) {
  tool_ = t;
  const auto& cycle = xrToolCycle();
  for (std::size_t i = 0; i < cycle.size(); ++i)
    if (cycle[i].tool == t.tool && (cycle[i].sign == t.sign || t.tool == Tool::Smooth))
      toolIndex_ = i;
}

void XrInteraction::finishStroke() {
  if (!stroke_.empty()) {
    undo_.push(std::move(stroke_));
    ++strokes_;
  }
  stroke_ = {};
  painting_ = false;
}

XrInteraction::Update XrInteraction::update(const XrInputState& in, double dt) {
  Update out;
  dt = std::clamp(dt, 0.0, 0.1);  // a stalled frame must not paint a blob

  // A/B: the tool changes, strength and size carry over.
  const auto& cycle = xrToolCycle();
  const std::size_t n = cycle.size();
  if (in.nextTool || in.previousTool) {
    finishStroke();
    toolIndex_ = (toolIndex_ + (in.nextTool ? 1 : n - 1)) % n;
    tool_.tool = cycle[toolIndex_].tool;
    tool_.sign = cycle[toolIndex_].sign;
  }
  // Thumbstick: full deflection doubles (or halves) strength / size per second.
  const double dead = 0.15;
  if (std::abs(in.thumbstick.x) > dead)
    tool_.strength = std::clamp(tool_.strength * std::exp2(in.thumbstick.x * dt), 0.01, 1000.0);
  if (std::abs(in.thumbstick.y) > dead)
    tool_.shape.angleDegrees =
        std::clamp(tool_.shape.angleDegrees * std::exp2(in.thumbstick.y * dt), 0.1, 45.0);

  // Squeeze with hysteresis: the panel keeps its pose relative to the grip.
  if (in.rightGrip.valid) {
    const glm::dmat4 T_local_grip =
        poseMatrix(in.rightGrip.pose.position, in.rightGrip.pose.orientation);
    if (!grabbing_ && in.squeeze > 0.5f) {
      grabbing_ = true;
      finishStroke();
      selection_.endDrag();
      T_grip_flat_ = glm::inverse(T_local_grip) * T_local_flat_;
    } else if (grabbing_ && in.squeeze < 0.4f) {
      grabbing_ = false;
    }
    if (grabbing_) T_local_flat_ = T_local_grip * T_grip_flat_;
  } else {
    grabbing_ = false;
  }

  pointer_.reset();
  if (in.rightAim.valid) {
    const glm::dvec3 dir = in.rightAim.pose.orientation * glm::dvec3(0, 0, -1);
    pointer_ =
        interaction::pointerFromPose(glm::inverse(T_local_flat_), in.rightAim.pose.position, dir);
  }
  if (selectMode_) {
    pointer_.reset();
    if (!grabbing_) selection_.update(in, T_local_flat_);
    return out;
  }
  const bool pressing = in.trigger > 0.02f && pointer_ && !grabbing_;
  if (!pressing) {
    if (painting_) finishStroke();
    return out;
  }
  painting_ = true;
  if (dt <= 0.0) return out;
  auto weights = index_.evaluate(*pointer_, tool_.shape);
  if (weights.empty()) return out;
  interaction::ChangeSet cs = interaction::applyTool(shell_, weights, tool_, dt, in.trigger);
  if (cs.empty()) return out;
  std::uint32_t first = cs.firstVertex(), last = cs.lastVertex();
  if (cs.movedVertices) {
    // Normals and frames changed on the moved vertices' 2-ring.
    std::vector<std::uint32_t> moved;
    for (const auto& c : cs.changes) moved.push_back(c.vertex);
    for (std::uint32_t v : interaction::frameRegion(shell_, moved)) {
      first = std::min(first, v);
      last = std::max(last, v);
    }
  }
  stroke_.merge(cs);
  out.first = first;
  out.count = last - first + 1;
  out.movedVertices = cs.movedVertices;
  return out;
}

}  // namespace thinvol::app
