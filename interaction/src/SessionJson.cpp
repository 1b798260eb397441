// session.json: the settings of a session and the sizes and hashes of its
// data files. Written by us, so reading is strict: every key we write must be
// there with the right type and a sane value (keys we do not know are
// ignored); any problem is one message naming the key.
#include "SessionJson.hpp"

#include <cmath>
#include <cstdio>

namespace thinvol::interaction::detail {

namespace {

const char* kFormatName = "thinvol-session";

json vec3Json(const glm::dvec3& v) {
  return json::array({v.x, v.y, v.z});
}

json fileJson(const SessionInputFile& f) {
  return json{{"path", f.path}, {"size", f.size}, {"mtime_ns", f.mtimeNs}};
}

SessionInputFile fileFrom(const json& o, const std::string& path) {
  SessionInputFile f;
  f.path = needString(o, path, "path");
  if (f.path.empty()) throw SchemaError{join(path, "path") + ": empty"};
  f.size = needUint(o, path, "size");
  f.mtimeNs = needInt(o, path, "mtime_ns");
  return f;
}

// A key added after version 1 was first written: absent -> fallback (older
// session files still load, with the defaults); present, it must be a bool.
bool optionalBool(const json& o, const std::string& path, const char* key, bool fallback) {
  return o.contains(key) ? needBool(o, path, key) : fallback;
}

// An optional object: absent or null -> nullopt.
const json* optionalObject(const json& o, const std::string& path, const char* key) {
  auto it = o.find(key);
  if (it == o.end() || it->is_null()) return nullptr;
  if (!it->is_object()) throw SchemaError{join(path, key) + ": expected an object or null"};
  return &*it;
}

json inputsJson(const SessionInputs& in) {
  json j;
  j["demo"] = in.demo.empty() ? json(nullptr) : json(in.demo);
  j["volume"] = in.volume ? fileJson(*in.volume) : json(nullptr);
  j["curved"] = in.curved ? fileJson(*in.curved) : json(nullptr);
  j["flat"] = in.flat ? fileJson(*in.flat) : json(nullptr);
  j["flat_from_uv"] = in.flatFromUV;
  j["mesh_units"] = in.meshUnits;
  j["mesh_space"] = in.meshSpace;
  if (in.raw) {
    j["raw"] = json{{"dims", in.raw->dims},
                    {"type", in.raw->type},
                    {"spacing", in.raw->spacing},
                    {"header_bytes", in.raw->headerBytes},
                    {"big_endian", in.raw->bigEndian}};
  } else {
    j["raw"] = nullptr;
  }
  return j;
}

SessionInputs inputsFrom(const json& o) {
  const std::string p = "inputs";
  SessionInputs in;
  const json& demo = need(o, p, "demo");
  if (!demo.is_null()) {
    if (!demo.is_string() || demo.get<std::string>().empty())
      throw SchemaError{"inputs.demo: expected a phantom name or null"};
    in.demo = demo.get<std::string>();
  }
  for (auto [key, slot] : {std::pair{"volume", &in.volume}, std::pair{"curved", &in.curved},
                           std::pair{"flat", &in.flat}}) {
    need(o, p, key);
    if (const json* f = optionalObject(o, p, key)) *slot = fileFrom(*f, join(p, key));
  }
  in.flatFromUV = needBool(o, p, "flat_from_uv");
  in.meshUnits = needString(o, p, "mesh_units");
  if (in.meshUnits != "physical" && in.meshUnits != "voxel")
    throw SchemaError{"inputs.mesh_units: expected \"physical\" or \"voxel\""};
  in.meshSpace = o.contains("mesh_space") ? needString(o, p, "mesh_space") : "lps";
  if (in.meshSpace != "lps" && in.meshSpace != "ras")
    throw SchemaError{"inputs.mesh_space: expected \"lps\" or \"ras\""};
  need(o, p, "raw");
  if (const json* r = optionalObject(o, p, "raw")) {
    SessionRawVolume raw;
    const std::string rp = "inputs.raw";
    const json& dims = need(*r, rp, "dims");
    if (!dims.is_array() || dims.size() != 3)
      throw SchemaError{"inputs.raw.dims: expected three integers"};
    for (const json& d : dims) {
      if (!d.is_number_integer() || d.get<std::int64_t>() <= 0 || d.get<std::int64_t>() > (1 << 30))
        throw SchemaError{"inputs.raw.dims: expected three positive integers"};
      raw.dims.push_back(d.get<int>());
    }
    raw.type = needString(*r, rp, "type");
    const json& sp = need(*r, rp, "spacing");
    if (!sp.is_array() || (sp.size() != 0 && sp.size() != 3))
      throw SchemaError{"inputs.raw.spacing: expected [] or three numbers"};
    for (const json& s : sp) raw.spacing.push_back(asNumber(s, "inputs.raw.spacing"));
    raw.headerBytes = needUint(*r, rp, "header_bytes");
    raw.bigEndian = needBool(*r, rp, "big_endian");
    in.raw = raw;
  }
  // No flat file and no UVs: M_flat was flattened from M_curv on load.
  if (in.demo.empty() && (!in.volume || !in.curved))
    throw SchemaError{"inputs: neither a demo nor volume and curved files"};
  return in;
}

json cameraJson(const Camera& c) {
  return json{{"kind", c.kind == Camera::Kind::Orthographic ? "ortho" : "persp"},
              {"width", c.width},
              {"height", c.height},
              {"eye", vec3Json(c.eye)},
              {"target", vec3Json(c.target)},
              {"up", vec3Json(c.up)},
              {"fov_y_deg", c.fovYDegrees},
              {"ortho_width", c.orthoWidth},
              {"ortho_height", c.orthoHeight}};
}

Camera cameraFrom(const json& o) {
  const std::string p = "view.camera";
  Camera c;
  std::string kind = needString(o, p, "kind");
  if (kind != "persp" && kind != "ortho")
    throw SchemaError{"view.camera.kind: expected \"persp\" or \"ortho\""};
  c.kind = kind == "ortho" ? Camera::Kind::Orthographic : Camera::Kind::Perspective;
  std::int64_t w = needInt(o, p, "width"), h = needInt(o, p, "height");
  if (w < 1 || h < 1 || w > 16384 || h > 16384)
    throw SchemaError{"view.camera: width and height must lie in 1..16384"};
  c.width = int(w);
  c.height = int(h);
  c.eye = needVec3(o, p, "eye");
  c.target = needVec3(o, p, "target");
  c.up = needVec3(o, p, "up");
  c.fovYDegrees = needNumberIn(o, p, "fov_y_deg", 1e-3, 179.9);
  c.orthoWidth = needNumberIn(o, p, "ortho_width", 1e-9, kMaxCoordinate);
  c.orthoHeight = needNumberIn(o, p, "ortho_height", 1e-9, kMaxCoordinate);
  if (glm::length(c.target - c.eye) == 0.0)
    throw SchemaError{"view.camera: eye and target must differ"};
  return c;
}

json renderJson(const RenderParams& r) {
  json j{{"mode", std::string(toString(r.mode))},
         {"tf_min", r.tfMin},
         {"tf_max", r.tfMax},
         {"iso", r.iso},
         {"step_voxels", r.stepVoxels},
         {"opacity_scale", r.opacityScale},
         {"early_termination_alpha", r.earlyTerminationAlpha},
         {"iso_refinement", r.isoRefinement},
         {"draw_surface", r.drawSurface},
         {"preintegrated", r.preintegrated},
         {"constant_thickness", r.constantThickness},
         {"empty_space_skipping", r.emptySpaceSkipping},
         {"wireframe", r.wireframe}};
  j["crop"] =
      r.crop ? json{{"lo", vec3Json(r.crop->lo)}, {"hi", vec3Json(r.crop->hi)}} : json(nullptr);
  return j;
}

RenderParams renderFrom(const json& o) {
  const std::string p = "render";
  RenderParams r;
  auto mode = parseRenderMode(needString(o, p, "mode"));
  if (!mode) throw SchemaError{"render.mode: unknown render mode"};
  r.mode = *mode;
  // Data values: within float's range (volumes hold at most float32).
  r.tfMin = needNumberIn(o, p, "tf_min", -3e38, 3e38);
  r.tfMax = needNumberIn(o, p, "tf_max", -3e38, 3e38);
  r.iso = needNumberIn(o, p, "iso", -3e38, 3e38);
  r.stepVoxels = needNumber(o, p, "step_voxels");
  // As --step takes it: a step far below a voxel would make the march's
  // sample count overflow.
  if (!(r.stepVoxels >= 1e-3 && r.stepVoxels <= 64.0))
    throw SchemaError{"render.step_voxels: must be within 0.001 .. 64 (as --step)"};
  // As config/render.toml takes them.
  r.opacityScale = needNumberIn(o, p, "opacity_scale", 0.0, 1e3);
  r.earlyTerminationAlpha = needNumberIn(o, p, "early_termination_alpha", 0.5, 2.0);
  std::int64_t refine = needInt(o, p, "iso_refinement");
  if (refine < 0 || refine > 64) throw SchemaError{"render.iso_refinement: must lie in 0..64"};
  r.isoRefinement = int(refine);
  r.drawSurface = needBool(o, p, "draw_surface");
  const RenderParams defaults;
  r.preintegrated = optionalBool(o, p, "preintegrated", defaults.preintegrated);
  r.constantThickness = optionalBool(o, p, "constant_thickness", defaults.constantThickness);
  r.emptySpaceSkipping = optionalBool(o, p, "empty_space_skipping", defaults.emptySpaceSkipping);
  r.wireframe = optionalBool(o, p, "wireframe", defaults.wireframe);
  need(o, p, "crop");
  if (const json* c = optionalObject(o, p, "crop")) {
    r.crop = Box{needVec3(*c, "render.crop", "lo"), needVec3(*c, "render.crop", "hi")};
    if (!(r.crop->lo.x < r.crop->hi.x && r.crop->lo.y < r.crop->hi.y &&
          r.crop->lo.z < r.crop->hi.z))
      throw SchemaError{"render.crop: lo must lie below hi on every axis"};
  }
  return r;
}

json toolJson(const ToolSettings& t) {
  return json{{"tool", std::string(toString(t.tool))},
              {"sign", t.sign},
              {"strength", t.strength},
              {"brush", t.shape.kind == BrushShape::Kind::Cylinder ? "cylinder" : "cone"},
              {"angle_deg", t.shape.angleDegrees},
              {"radius", t.shape.radius}};
}

ToolSettings toolFrom(const json& o) {
  const std::string p = "tool";
  ToolSettings t;
  auto tool = parseTool(needString(o, p, "tool"));
  if (!tool) throw SchemaError{"tool.tool: unknown tool"};
  t.tool = *tool;
  std::int64_t sign = needInt(o, p, "sign");
  if (sign != 1 && sign != -1) throw SchemaError{"tool.sign: expected 1 or -1"};
  t.sign = int(sign);
  t.strength = needNumberIn(o, p, "strength", 0.0, kMaxStrength);
  std::string brush = needString(o, p, "brush");
  if (brush != "cone" && brush != "cylinder")
    throw SchemaError{"tool.brush: expected \"cone\" or \"cylinder\""};
  t.shape.kind = brush == "cylinder" ? BrushShape::Kind::Cylinder : BrushShape::Kind::Cone;
  t.shape.angleDegrees = needNumberIn(o, p, "angle_deg", 1e-3, 89.9);
  t.shape.radius = needNumberIn(o, p, "radius", 1e-6, kMaxBrushRadius);
  return t;
}

}  // namespace

std::string join(const std::string& path, const char* key) {
  return path.empty() ? std::string(key) : path + "." + key;
}

const json& need(const json& o, const std::string& path, const char* key) {
  if (!o.is_object())
    throw SchemaError{(path.empty() ? "top level" : path) + ": expected an object"};
  auto it = o.find(key);
  if (it == o.end()) throw SchemaError{"missing key '" + join(path, key) + "'"};
  return *it;
}

const json& needObject(const json& o, const std::string& path, const char* key) {
  const json& v = need(o, path, key);
  if (!v.is_object()) throw SchemaError{join(path, key) + ": expected an object"};
  return v;
}

double asNumber(const json& j, const std::string& path) {
  if (!j.is_number()) throw SchemaError{path + ": expected a number"};
  double d = j.get<double>();
  if (!std::isfinite(d)) throw SchemaError{path + ": not finite"};
  return d;
}

double needNumber(const json& o, const std::string& path, const char* key) {
  return asNumber(need(o, path, key), join(path, key));
}

std::int64_t needInt(const json& o, const std::string& path, const char* key) {
  const json& v = need(o, path, key);
  if (!v.is_number_integer()) throw SchemaError{join(path, key) + ": expected an integer"};
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(INT64_MAX))
    throw SchemaError{join(path, key) + ": out of range"};
  return v.get<std::int64_t>();
}

std::uint64_t needUint(const json& o, const std::string& path, const char* key) {
  const json& v = need(o, path, key);
  if (!v.is_number_integer() || (!v.is_number_unsigned() && v.get<std::int64_t>() < 0))
    throw SchemaError{join(path, key) + ": expected a non-negative integer"};
  return v.get<std::uint64_t>();
}

bool needBool(const json& o, const std::string& path, const char* key) {
  const json& v = need(o, path, key);
  if (!v.is_boolean()) throw SchemaError{join(path, key) + ": expected true or false"};
  return v.get<bool>();
}

std::string needString(const json& o, const std::string& path, const char* key) {
  const json& v = need(o, path, key);
  if (!v.is_string()) throw SchemaError{join(path, key) + ": expected a string"};
  return v.get<std::string>();
}

glm::dvec3 needVec3(const json& o, const std::string& path, const char* key) {
  const json& v = need(o, path, key);
  std::string name = join(path, key);
  if (!v.is_array() || v.size() != 3) throw SchemaError{name + ": expected [x, y, z]"};
  const glm::dvec3 p(asNumber(v[0], name), asNumber(v[1], name), asNumber(v[2], name));
  for (int i = 0; i < 3; ++i)
    if (std::abs(p[i]) > kMaxCoordinate) throw SchemaError{name + ": beyond 1e9 mm"};
  return p;
}

double needNumberIn(const json& o, const std::string& path, const char* key, double lo,
                    double hi) {
  const double d = needNumber(o, path, key);
  if (!(d >= lo && d <= hi)) {
    char range[96];
    std::snprintf(range, sizeof range, ": must lie in %g .. %g", lo, hi);
    throw SchemaError{join(path, key) + range};
  }
  return d;
}

std::string hashToHex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

json sessionToJson(const SessionIndex& index) {
  const SessionSettings& s = index.settings;
  json j;
  j["format"] = kFormatName;
  j["version"] = kSessionFormatVersion;
  j["inputs"] = inputsJson(s.inputs);
  j["view"] = json{{"front", s.front}, {"back", s.back}, {"context", s.context}};
  j["view"]["overlay"] = s.overlay.empty() ? json(nullptr) : json(s.overlay);
  j["view"]["camera"] = s.camera ? cameraJson(*s.camera) : json(nullptr);
  j["render"] = renderJson(s.render);
  j["tool"] = toolJson(s.tool);
  j["mesh"] = json{{"vertices", index.vertices}, {"faces", index.faces}};
  json files = json::object();
  for (const auto& [name, rec] : index.files)
    files[name] = json{{"bytes", rec.bytes}, {"fnv1a64", hashToHex(rec.hash)}};
  j["files"] = files;
  return j;
}

SessionIndex sessionFromJson(const json& j) {
  auto format = j.is_object() ? j.find("format") : j.end();
  if (!j.is_object() || format == j.end() || !format->is_string() ||
      format->get<std::string>() != kFormatName)
    throw SchemaError{"not a thinvol session (no \"format\": \"thinvol-session\")"};
  std::int64_t version = needInt(j, "", "version");
  if (version != kSessionFormatVersion)
    throw SchemaError{"format version " + std::to_string(version) + " is not supported (this " +
                      "build reads version " + std::to_string(kSessionFormatVersion) + ")"};
  SessionIndex index;
  SessionSettings& s = index.settings;
  s.inputs = inputsFrom(needObject(j, "", "inputs"));
  const json& view = needObject(j, "", "view");
  s.front = needNumberIn(view, "view", "front", 0.0, kMaxRayLength);
  s.back = needNumberIn(view, "view", "back", 0.0, kMaxRayLength);
  if (s.front < 0.0 || s.back < 0.0) throw SchemaError{"view.front/back: must be >= 0"};
  s.context = needBool(view, "view", "context");
  // Added in the same version 1 (absent in older files: no overlay).
  if (auto it = view.find("overlay"); it != view.end() && !it->is_null()) {
    if (!it->is_string() || (*it != "distortion" && *it != "crossing"))
      throw SchemaError{"view.overlay: expected \"distortion\", \"crossing\" or null"};
    s.overlay = it->get<std::string>();
  }
  need(view, "view", "camera");
  if (const json* c = optionalObject(view, "view", "camera")) s.camera = cameraFrom(*c);
  s.render = renderFrom(needObject(j, "", "render"));
  s.tool = toolFrom(needObject(j, "", "tool"));
  const json& mesh = needObject(j, "", "mesh");
  index.vertices = needUint(mesh, "mesh", "vertices");
  index.faces = needUint(mesh, "mesh", "faces");
  if (index.vertices > (std::uint64_t(1) << 32) || index.faces > (std::uint64_t(1) << 34))
    throw SchemaError{"mesh: implausible vertex or face count"};
  const json& files = needObject(j, "", "files");
  for (const char* name : {kCurvedFile, kRayLengthsFile}) {
    const json& f = needObject(files, "files", name);
    std::string p = join("files", name);
    FileRecord rec;
    rec.bytes = needUint(f, p, "bytes");
    std::string hex = needString(f, p, "fnv1a64");
    if (hex.size() != 16 || hex.find_first_not_of("0123456789abcdef") != std::string::npos)
      throw SchemaError{p + ".fnv1a64: expected 16 lower-case hex digits"};
    rec.hash = std::stoull(hex, nullptr, 16);
    index.files[name] = rec;
  }
  return index;
}

}  // namespace thinvol::interaction::detail
