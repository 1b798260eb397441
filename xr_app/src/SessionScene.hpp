// Sessions on the command line: the data options of a session's inputs and
// back, and opening a session folder into a loaded scene and its Shell
// (shared by `apply` and, later, `desktop --session` / `xr --session`).
#pragma once

#include <filesystem>
#include <string>

#include "SceneInputs.hpp"
#include "interaction/Session.hpp"
#include "scene/Result.hpp"
#include "scene/Shell.hpp"

namespace thinvol::app {

// Stats the input files named by o (call before loading them: a file changed
// in between is then refused by the next load, never silently accepted).
Result<interaction::SessionInputs> sessionInputsFrom(const SceneInputOptions& o);
// The data options that load a session's inputs again (maxMemory, saveFlat
// and quiet left at their defaults).
SceneInputOptions sceneInputsFrom(const interaction::SessionInputs& in);

struct OpenedSession {
  interaction::SessionData data;  // curved/front/back moved into shell
  LoadedScene scene;              // scene.mesh moved into shell; its flat copied back
  Shell shell;
};

// loadSession + loadScene of its inputs + restoreShell; one Error on anything.
// From `runtime` only what is not part of a session is used: --max-memory,
// --save-flat and quiet.
Result<OpenedSession> openSession(const std::filesystem::path& dir,
                                  const SceneInputOptions& runtime);

}  // namespace thinvol::app
