#!/usr/bin/env bash
# Rewrites tests/expected_images/ from the current CPU reference renderer.
# Run on purpose only, after checking the new images, and commit them.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
preset=${1:-release}
cmake --build --preset "$preset" --target thinvol_scene_tests
THINVOL_REBASELINE=1 "build/$preset/tests/thinvol_scene_tests" --gtest_filter='Phantoms/GoldenImages.*'
git status --short tests/expected_images
