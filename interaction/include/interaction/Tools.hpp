// Tools (paper Sect. 4, spec §4) applied to the Shell: ray length front /
// back / both (±s·w·Δt, clamped at 0), vertex move along M_curv's normal
// (±s·w·Δt, frames of the touched vertices and their 1-rings recomputed), and
// smooth (front/back relaxed towards the 1-ring mean at rate s·w·Δt, capped
// at the mean).
//
// Exactly, with s = strength · pressure and w the brush weight of vertex v:
//   front / back / both: ℓ ← max(0, ℓ + sign·s·w·Δt) for the chosen length(s).
//   vertex: p_v ← p_v + sign·s·w·Δt·n_v, n_v the vertex normal before this
//           application (all vertices move along their old normals, so the
//           result does not depend on the order of the vertices); then the
//           normals and frames around the moved vertices are recomputed.
//   smooth: ℓ ← ℓ + λ (mean − ℓ) for front and back, with λ = clamp(s·w·Δt,
//           0, 1) and mean the average of ℓ over v's 1-ring, taken before
//           this application (Jacobi, order-independent). λ <= 1 never
//           overshoots the mean, so the result stays >= 0. Sign is ignored.
#pragma once

#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include "interaction/Brush.hpp"
#include "interaction/ChangeSet.hpp"
#include "scene/Shell.hpp"

namespace thinvol::interaction {

// Offset paints the signed slab offset (Shell::offset, mm) like Front/Back
// paint their lengths: sign +1 moves the slab away from the viewer.
enum class Tool { Front, Back, Both, Vertex, Smooth, Offset };
std::string_view toString(Tool t);  // "front", "back", "both", "vertex", "smooth", "offset"
std::optional<Tool> parseTool(std::string_view s);

struct ToolSettings {
  Tool tool = Tool::Both;  // spec §4 defaults
  int sign = +1;           // +1 increase / along the normal, -1 decrease
  double strength = 2.0;   // units (mm) per second
  BrushShape shape;        // cone of 2.5°
};

// Applies the tool for dt seconds at the given pressure (0..1, scales the
// strength) to the vertices in `weights`; returns what changed.
// Preconditions (CHECKed, programming errors): sign is +1 or -1, strength,
// dt >= 0 and pressure finite, every vertex in range and listed once (any
// order; BrushIndex::evaluate's sorted output is the usual input). Pressure
// is clamped to [0, 1]. Only vertices whose values actually change are
// recorded (a length already at 0 pushed further down is not).
ChangeSet applyTool(Shell& shell, const std::vector<VertexWeight>& weights,
                    const ToolSettings& settings, double dt, double pressure = 1.0);

// The vertices whose normal or frame can depend on the positions of `moved`
// (sorted, each once): their 2-ring. A normal reads the positions of its
// vertex's 1-ring, and its isolated-normal fallback (spec §2) the 1-rings
// of the neighbours; a frame reads its own normal and its 1-ring's positions.
// This is the range the renderer re-uploads frames for after a vertex move.
std::vector<std::uint32_t> frameRegion(const Shell& shell, const std::vector<std::uint32_t>& moved);

// Recomputes normals and frames of the given moved vertices and their
// 1-rings (and the 1-rings of those, whose normals depend on the moved
// positions) in place; equal to Shell::recomputeFrames() on those vertices.
// Bit for bit: the same per-vertex functions (vertexNormal, vertexFrame) run
// on the same inputs. Shell::fallbacks is left as it was, since the counts
// the old positions contributed are unknown here; use the overload below to
// keep the counts exact.
void updateFramesAround(Shell& shell, const std::vector<std::uint32_t>& moved);

// The same, and keeps Shell::fallbacks equal to what a full recompute would
// count: previousPositions[i] is where moved[i] was before the move, so the
// region's old contributions can be subtracted and the new ones added.
void updateFramesAround(Shell& shell, const std::vector<std::uint32_t>& moved,
                        const std::vector<glm::dvec3>& previousPositions);

// Applies a change set's "after" (redo) or "before" (undo) values; with
// movedVertices, also the positions, then the normals, frames and fallback
// counts around them (exact, as above).
void applyChangeSet(Shell& shell, const ChangeSet& cs, bool forward);

// Every vertex's slab offset to f(offset) (the panel's offset slider sets a
// constant; a layer step adds one voxel, keeping what was painted); returns
// what changed, for the undo stack.
ChangeSet mapOffsets(Shell& shell, const std::function<double(double)>& f);

}  // namespace thinvol::interaction
