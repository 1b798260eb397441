#!/usr/bin/env bash
# Renders the README's pictures from the built-in demo scroll: the classical
# view (windings overlap) beside the thin view (the text unrolled).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bin=${THINVOL_BIN:-build/release/thinvol}
mkdir -p docs/images
"$bin" render --cpu --demo scroll --context --size 480x360 --mode dvr -o docs/images/readme_scroll_context.png
"$bin" render --cpu --demo scroll --fit --size 900 -o docs/images/readme_scroll_thin.png
