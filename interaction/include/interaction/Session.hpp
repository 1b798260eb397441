// Session folders (spec §4): session.json (inputs, view and render
// parameters, tool settings), curved.ply (current M_curv) and
// ray_lengths.csv (`vertex,front,back`, or `vertex,front,back,offset` when
// some vertex has a slab offset). Undo history is not persisted.
//
// Crash safety: session.json is the single commit point. A save writes the
// data files as curved.next.ply / ray_lengths.next.csv (each atomically:
// temporary file, fsync, rename, fsync of the folder), then session.json,
// which records their byte sizes and FNV-1a hashes, and only then renames the
// ".next" files over the final names. A reader takes, for each data file, the
// final or the ".next" one whose size and hash match session.json, so a save
// killed at any moment leaves either the previous or the new session
// loadable, never a mix. The next save first completes (or discards) what an
// interrupted one left behind. One writer per folder at a time.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "interaction/Tools.hpp"
#include "scene/Camera.hpp"
#include "scene/Mesh.hpp"
#include "scene/RenderParams.hpp"
#include "scene/Result.hpp"
#include "scene/Shell.hpp"

namespace thinvol::interaction {

inline constexpr int kSessionFormatVersion = 1;

// An input file (or folder) as it was when the session was saved. A folder
// (TIFF slices, DICOM series) is summarised by the total size of the regular
// files directly inside it and the latest of their and its own mtimes.
struct SessionInputFile {
  std::string path;  // absolute, lexically normal
  std::uint64_t size = 0;
  std::int64_t mtimeNs = 0;
  bool operator==(const SessionInputFile&) const = default;
};

// Stats path now (absolute path, size, mtime); an Io error if it is missing.
// An http(s) URL is kept as it is (size and mtime 0): remote stores are
// taken as unchanging.
Result<SessionInputFile> describeInputFile(const std::filesystem::path& path);

// Raw-volume options needed to read the volume again.
struct SessionRawVolume {
  std::vector<int> dims;        // X, Y, Z
  std::string type;             // "uint8", "int16", "uint16", "float32"
  std::vector<double> spacing;  // empty: the reader's default
  std::uint64_t headerBytes = 0;
  bool bigEndian = false;
  bool operator==(const SessionRawVolume&) const = default;
};

// Where the data came from: a built-in phantom or files (spec §4).
struct SessionInputs {
  std::string demo;  // non-empty: the built-in phantom, no files
  // flat absent and flatFromUV false: M_flat is flattened from M_curv on
  // load (deterministic for the same file).
  std::optional<SessionInputFile> volume, curved, flat;
  bool flatFromUV = false;
  std::string meshUnits = "physical";  // "physical" or "voxel"
  std::string meshSpace = "lps";       // "lps" or "ras" (physical units: x and y negated on load)
  std::optional<SessionRawVolume> raw;
  bool operator==(const SessionInputs&) const = default;
};

struct SessionSettings {
  SessionInputs inputs;
  // Every RenderParams field: mode, transfer function, iso, step, crop, the
  // march options (preintegrated, constantThickness, emptySpaceSkipping)
  // and the classical view's wireframe.
  RenderParams render;
  double front = 1.0, back = 1.0;  // the global --front/--back the session started from
  bool context = false;            // classical view
  std::string overlay;             // the thin view's --overlay: "", "distortion" or "crossing"
  std::optional<Camera> camera;    // absent: the view's default framing
  ToolSettings tool;               // the tool in use
};

// Everything a session folder holds, validated.
struct SessionData {
  SessionSettings settings;
  std::vector<glm::dvec3> curved;   // M_curv as stored (float precision, see restoreShell)
  std::vector<Face> faces;          // curved.ply's faces
  std::vector<double> front, back;  // per vertex, exactly as saved
  std::vector<double> offset;       // per vertex (all 0 when the file has no offset column)
};

// Writes the session into dir (created if missing). curved, front and back
// have one entry per vertex; faces are M_curv's (== M_flat's).
Result<void> saveSession(const std::filesystem::path& dir, const SessionSettings& settings,
                         const std::vector<glm::dvec3>& curved, const std::vector<Face>& faces,
                         const std::vector<double>& front, const std::vector<double>& back,
                         const std::vector<double>& offset = {});
Result<void> saveSession(const std::filesystem::path& dir, const SessionSettings& settings,
                         const Shell& shell);

// Reads and validates a session folder: session.json (syntax, keys, types,
// version), the data files against the sizes and hashes it records, their
// contents (vertex rows 0..n-1 in order, finite non-negative lengths, vertex
// and face counts), and that input files still have the recorded size and
// mtime. Any failure is one Error naming the file; nothing is half-loaded.
Result<SessionData> loadSession(const std::filesystem::path& dir);

// Builds the Shell of a loaded session from its inputs' mesh pair (which the
// caller loaded from data.settings.inputs): checks that vertex count and
// faces match, takes M_curv from the session and front/back per vertex, and
// computes frames once. curved.ply stores float: a stored position equal to
// the input's position rounded to float takes the input's double value, so
// vertices that were never moved are restored exactly.
Result<Shell> restoreShell(const SessionData& data, MeshPair inputs, const std::string& sessionName,
                           const FrameTolerances& tol = {});

// FNV-1a, 64 bit: the content check of the data files (not cryptographic:
// it detects truncation and files from another save, not tampering).
std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t h = 0xcbf29ce484222325ull);

}  // namespace thinvol::interaction
