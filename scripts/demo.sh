#!/usr/bin/env bash
# Sets up a fresh machine, builds the release preset and runs the main job on
# the built-in demo (`thinvol` with no arguments).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh
# Not .deps/env.sh: the Monado built there (simulated HMD, null compositor)
# is for the tests; the main job finds a user's own OpenXR runtime through the
# loader's active_runtime.json, else opens the window, else renders headless.
cmake --preset release
cmake --build --preset release
exec build/release/thinvol "$@"
