// The strokes file of `thinvol apply` (spec §4) and its replay.
#include "interaction/Strokes.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "SessionJson.hpp"

namespace thinvol::interaction {

namespace {

using detail::json;
using detail::SchemaError;

const std::set<std::string> kKeys = {"tool",   "sign",   "strength",  "angle_deg",
                                     "radius", "origin", "direction", "duration_s"};

Stroke strokeFrom(const json& o) {
  if (!o.is_object()) throw SchemaError{"expected an object {\"tool\": ..., ...}"};
  for (const auto& [key, _] : o.items())
    if (!kKeys.count(key)) throw SchemaError{"unknown key '" + key + "'"};
  Stroke s;
  std::string tool = detail::needString(o, "", "tool");
  auto t = parseTool(tool);
  if (!t)
    throw SchemaError{"tool: '" + tool +
                      "' is not one of \"front\", \"back\", \"both\", \"vertex\", \"smooth\""};
  s.settings.tool = *t;
  const json& sign = detail::need(o, "", "sign");
  if (!sign.is_number_integer() ||
      (sign.get<std::int64_t>() != 1 && sign.get<std::int64_t>() != -1))
    throw SchemaError{"sign: expected 1 or -1"};
  s.settings.sign = sign.get<int>();
  s.settings.strength = detail::needNumber(o, "", "strength");
  if (s.settings.strength < 0.0) throw SchemaError{"strength: must be >= 0 (use sign for -)"};
  if (s.settings.strength > detail::kMaxStrength)
    throw SchemaError{"strength: must be at most 10000 mm/s"};
  const bool cone = o.contains("angle_deg"), cylinder = o.contains("radius");
  if (cone == cylinder)
    throw SchemaError{"give exactly one of \"angle_deg\" (cone) or \"radius\" (cylinder)"};
  if (cone) {
    s.settings.shape.kind = BrushShape::Kind::Cone;
    s.settings.shape.angleDegrees = detail::needNumber(o, "", "angle_deg");
    if (!(s.settings.shape.angleDegrees > 0.0 && s.settings.shape.angleDegrees < 90.0))
      throw SchemaError{"angle_deg: must lie in (0, 90)"};
  } else {
    s.settings.shape.kind = BrushShape::Kind::Cylinder;
    s.settings.shape.radius = detail::needNumber(o, "", "radius");
    if (!(s.settings.shape.radius > 0.0 && s.settings.shape.radius <= detail::kMaxBrushRadius))
      throw SchemaError{"radius: must lie in (0, 1e6] mm"};
  }
  s.ray.origin = detail::needVec3(o, "", "origin");
  s.ray.direction = detail::needVec3(o, "", "direction");
  if (!(glm::length(s.ray.direction) > 0.0)) throw SchemaError{"direction: must not be zero"};
  s.durationS = detail::needNumber(o, "", "duration_s");
  if (!(s.durationS >= 0.0 && s.durationS <= detail::kMaxStrokeSeconds))
    throw SchemaError{"duration_s: must lie in 0 .. 3600"};
  return s;
}

}  // namespace

Result<std::vector<Stroke>> parseStrokes(const std::string& text, const std::string& where) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    // nlohmann's message: "[json.exception.parse_error.101] parse error at line 1, ..."
    // (or out_of_range.406 for a number such as 1e999).
    std::string m = e.what();
    std::size_t b = m.find("] ");
    return badInput(where, "not valid JSON: " + (b == std::string::npos ? m : m.substr(b + 2)));
  }
  if (!root.is_array())
    return badInput(where, "expected a JSON list of strokes [{\"tool\": ..., ...}, ...]");
  std::vector<Stroke> strokes;
  strokes.reserve(root.size());
  for (std::size_t i = 0; i < root.size(); ++i) {
    try {
      strokes.push_back(strokeFrom(root[i]));
    } catch (const SchemaError& e) {
      return badInput(where, "stroke " + std::to_string(i + 1) + ": " + e.what);
    } catch (const json::exception& e) {
      return badInput(where, "stroke " + std::to_string(i + 1) + ": " + e.what());
    }
  }
  return strokes;
}

Result<std::vector<Stroke>> readStrokesFile(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return ioError(path.string(), "cannot open the strokes file");
  std::stringstream ss;
  ss << f.rdbuf();
  if (f.bad()) return ioError(path.string(), "cannot read the strokes file");
  return parseStrokes(ss.str(), path.string());
}

ReplayResult replayStrokes(Shell& shell, const BrushIndex& index,
                           const std::vector<Stroke>& strokes) {
  ReplayResult r;
  for (const Stroke& s : strokes) {
    std::vector<VertexWeight> weights = index.evaluate(s.ray, s.settings.shape);
    ChangeSet cs = applyTool(shell, weights, s.settings, s.durationS);
    r.changes.merge(cs);
    ++r.strokes;
  }
  r.verticesTouched = r.changes.changes.size();
  return r;
}

}  // namespace thinvol::interaction
