// Subcommands: each registers its options on the CLI11 app and returns the
// callback that runs it. Callbacks return the exit code or an Error.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "scene/Result.hpp"

namespace thinvol::app {

struct GlobalOptions {
  bool verbose = false;
  bool quiet = false;
};

using CommandRun = std::function<Result<int>()>;

// An image file a command will write, checked before any work: a .png name
// (PNG is what is written), in a folder that exists, not a folder itself.
Result<void> checkPngOutput(const std::string& path, const std::string& option);

// Results are made beside their place and moved into it when complete, so
// an error or Ctrl+C leaves nothing half-written. normalOut: OUT without
// trailing separators ("a.zarr/" names a.zarr); sibling: OUT + what + pid.
std::filesystem::path normalOut(const std::string& text);
std::filesystem::path sibling(const std::filesystem::path& out, const char* what);
// Moves the finished tmp to out, replacing what was there (a store).
Result<void> moveIntoPlace(const std::filesystem::path& tmp, const std::filesystem::path& out);
// Moves a finished export folder to out: renamed when out does not exist,
// else its files replace theirs (layers/: the numbered layers only), and
// the user's other files in out stay.
Result<void> publishExport(const std::filesystem::path& staging, const std::filesystem::path& out);

CommandRun addRenderCommand(CLI::App& app, const GlobalOptions& g);
CommandRun addCheckCommand(CLI::App& app, const GlobalOptions& g);
CommandRun addDemoCommand(CLI::App& app, const GlobalOptions& g);
CommandRun addFlattenCommand(CLI::App& app, const GlobalOptions& g);
CommandRun addExportCommand(CLI::App& app, const GlobalOptions& g);
CommandRun addApplyCommand(CLI::App& app, const GlobalOptions& g);
CommandRun addBenchCommand(CLI::App& app, const GlobalOptions& g);
// thinvol convert: a volume into an OME-Zarr store (ConvertCommand.cpp).
CommandRun addConvertCommand(CLI::App& app, const GlobalOptions& g);
CommandRun addDesktopCommand(CLI::App& app, const GlobalOptions& g);
// `thinvol` with no subcommand: the main job on the built-in demo — XR if a
// runtime answers, else the desktop window if a display exists, else
// renderDemoHeadless (DesktopCommand.cpp).
// thinvol xr (XrCommand.cpp); exits kExitNoXrRuntime (3) without a runtime.
CommandRun addXrCommand(CLI::App& app, const GlobalOptions& g);
// For the main job (XrCommand.cpp): whether an OpenXR runtime with an HMD
// answers, and `thinvol xr --demo scroll`.
bool xrRuntimeAnswers(bool verbose);
Result<int> runXrDemo(const GlobalOptions& g);
// `thinvol` with no subcommand: the main job on the built-in demo.
Result<int> runMainJob(const GlobalOptions& g);
// The headless render of the demo scroll to thinvol-demo.png (RenderCommand.cpp).
Result<int> renderDemoHeadless(const GlobalOptions& g);

}  // namespace thinvol::app
