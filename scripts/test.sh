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
ctest --preset release
# The scene, interaction and CLI tests under ASan + UBSan (the asan preset) and a smoke run of every fuzz target.
scripts/sanitize.sh
