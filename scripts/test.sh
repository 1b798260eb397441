#!/usr/bin/env bash
# Sets up a fresh machine (Debian packages, Monado), builds the release preset
# and runs the whole test suite, then the sanitizer stage (scripts/sanitize.sh).
# This is the README's test command and what CI runs (.ci/run).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh
# shellcheck disable=SC1091
. .deps/env.sh
cmake --preset release
cmake --build --preset release
# The sanitizer build starts beside the release tests at the lowest CPU
# priority: it takes what the serial XR and desktop tests leave idle and
# yields to the tests otherwise.
log=build/sanitize-build.log
mkdir -p build
setsid nice -n 19 scripts/sanitize.sh build >"$log" 2>&1 &
build_pid=$!
# The release tests; the sanitizer build (its own process group) is stopped if they fail.
ctest --preset release || { kill -- "-$build_pid" 2>/dev/null || true; wait "$build_pid" || true; exit 1; }
wait "$build_pid" || { tail -n 60 "$log"; echo "error: the sanitizer build failed (the whole log: $log)" >&2; exit 1; }
# The scene, interaction and CLI tests under ASan + UBSan (the asan preset) and a smoke run of every fuzz target.
scripts/sanitize.sh
