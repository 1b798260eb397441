#!/usr/bin/env bash
# Renders the README's pictures from the built-in demo scroll: the classical
# view (windings overlap, the letters of all windings mix) beside the thin
# view (the sheet unrolled, the text readable). Opaque, over black.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bin=${THINVOL_BIN:-build/release/thinvol}
mkdir -p docs/images
"$bin" render --cpu --demo scroll --context --no-surface --tf-min 90 --tf-max 250 \
  --eye 90,-170,130 --target 0,0,64 --size 480x360 --opaque -q -o docs/images/readme_scroll_context.png
"$bin" render --cpu --demo scroll --fit --size 900 --opaque -q -o docs/images/readme_scroll_thin.png
