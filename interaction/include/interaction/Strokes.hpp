// Scripted strokes (spec §4): the JSON list `thinvol apply` reads, and their
// replay on a Shell through the same brush and tools the XR app uses.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "interaction/Brush.hpp"
#include "interaction/ChangeSet.hpp"
#include "interaction/Tools.hpp"
#include "scene/Result.hpp"
#include "scene/Shell.hpp"

namespace thinvol::interaction {

// One entry of the strokes file: the pointer held still for durationS
// seconds with the given tool (coordinates in M_flat's frame).
struct Stroke {
  ToolSettings settings;  // tool, sign, strength, cone angle or cylinder radius
  PointerRay ray;
  double durationS = 0.0;
};

// Parses a strokes list: an array of objects with exactly the keys "tool"
// ("front", "back", "both", "vertex" or "smooth"), "sign" (1 or -1),
// "strength" (>= 0), one of "angle_deg" (cone, 0 < α < 90) or "radius"
// (cylinder, > 0), "origin" and "direction" ([x, y, z], direction non-zero)
// and "duration_s" (>= 0). Errors are "stroke N: <what>" with N counted from
// 1; `where` (the file name) becomes the Error's where.
Result<std::vector<Stroke>> parseStrokes(const std::string& text, const std::string& where);
Result<std::vector<Stroke>> readStrokesFile(const std::filesystem::path& path);

struct ReplayResult {
  std::size_t strokes = 0;
  std::size_t verticesTouched = 0;  // distinct vertices inside at least one brush
  ChangeSet changes;                // all strokes merged (first before, last after)
};

// Applies the strokes in order. Time integration: each stroke is ONE
// application of applyTool with dt = duration_s, i.e. exactly the spec law
// ±s·w·Δt (clamped at 0) with w evaluated once on M_flat. For the ray-length
// tools that equals any subdivision of Δt (the law is linear up to the
// clamp, and M_flat, hence w, never changes); for "vertex" the move follows
// the normal at the stroke's start and for "smooth" the mean at its start —
// an interactive session applying per frame integrates those in small steps
// and can differ by O(Δt²). One application keeps scripts exact and
// independent of any frame rate.
ReplayResult replayStrokes(Shell& shell, const BrushIndex& index,
                           const std::vector<Stroke>& strokes);

}  // namespace thinvol::interaction
