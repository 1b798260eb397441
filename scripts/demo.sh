#!/usr/bin/env bash
# Sets up a fresh machine, builds the release preset and runs the main job on
# the built-in demo (`thinvol` with no arguments).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh
# shellcheck disable=SC1091
. .deps/env.sh
cmake --preset release
cmake --build --preset release
exec build/release/thinvol "$@"
