// The render options a session keeps that the view options' session merge
// (viewFromSession in apply and desktop) does not carry through ViewOptions:
// the march options (--preintegrated, --constant-thickness, --no-ess) and
// the classical view's --wireframe. They go straight into the resolved
// RenderParams, where the command line did not give them.
#pragma once

#include <CLI/CLI.hpp>

#include "scene/RenderParams.hpp"

namespace thinvol::app {

// Whether cmd has an option `name` and it was given (false for an option
// this build does not define).
bool optionGiven(const CLI::App* cmd, const char* name);

// The session's preintegrated (only for dvr), constantThickness,
// emptySpaceSkipping and wireframe into params, each unless its option was
// given on cmd (then params holds what the option said).
void keepSessionRenderOptions(RenderParams& params, const RenderParams& session,
                              const CLI::App* cmd);

}  // namespace thinvol::app
