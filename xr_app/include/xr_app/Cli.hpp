#pragma once

namespace thinvol::app {

// Parses argv, runs the subcommand, returns the exit code (0 ok, 2 bad input, 1 internal).
int runCli(int argc, char** argv);

}  // namespace thinvol::app
