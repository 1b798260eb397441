// session.json <-> SessionSettings, and the strict reading helpers shared by
// the session and strokes parsers (private to interaction: nlohmann-json is a
// private dependency).
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "interaction/Session.hpp"

namespace thinvol::interaction::detail {

using nlohmann::json;

// Thrown by the readers below with a message such as "view.front: expected a
// number"; caught by the parser that turns it into one Error. It never leaves
// the interaction library.
struct SchemaError {
  std::string what;
};

// `key` of object `o` (whose own path is `path`, "" at the root).
const json& need(const json& o, const std::string& path, const char* key);
std::string join(const std::string& path, const char* key);
const json& needObject(const json& o, const std::string& path, const char* key);
double needNumber(const json& o, const std::string& path, const char* key);
// The same within [lo, hi] ("<path>: must lie in lo .. hi").
double needNumberIn(const json& o, const std::string& path, const char* key, double lo,
                    double hi);
std::int64_t needInt(const json& o, const std::string& path, const char* key);
std::uint64_t needUint(const json& o, const std::string& path, const char* key);
bool needBool(const json& o, const std::string& path, const char* key);
std::string needString(const json& o, const std::string& path, const char* key);
// Each coordinate finite and at most kMaxCoordinate (mm) in magnitude.
constexpr double kMaxCoordinate = 1e9;
// The bounds of what sessions and strokes files may hold: brush strength
// (mm/s), brush radius (mm), front/back lengths (mm), a stroke's duration
// (s). Far beyond any use; they keep every edit's result finite and within
// float's range (curved.ply stores floats).
constexpr double kMaxStrength = 1e4, kMaxBrushRadius = 1e6, kMaxRayLength = 1e6;
constexpr double kMaxStrokeSeconds = 3600.0;
glm::dvec3 needVec3(const json& o, const std::string& path, const char* key);
// A finite number (j is the value itself, path its name).
double asNumber(const json& j, const std::string& path);

// The data files a session.json vouches for.
struct FileRecord {
  std::uint64_t bytes = 0;
  std::uint64_t hash = 0;  // FNV-1a 64
};
struct SessionIndex {
  SessionSettings settings;
  std::uint64_t vertices = 0, faces = 0;
  std::map<std::string, FileRecord> files;  // by final file name
};

inline constexpr const char* kCurvedFile = "curved.ply";
inline constexpr const char* kRayLengthsFile = "ray_lengths.csv";

json sessionToJson(const SessionIndex& index);
// Throws SchemaError. Checks "format" and "version" first.
SessionIndex sessionFromJson(const json& j);

std::string hashToHex(std::uint64_t h);

}  // namespace thinvol::interaction::detail
