#!/usr/bin/env bash
# The pictures of docs/desktop.md: the desktop window (view and panel) on the
# built-in demo scroll, thin view and classical view, under Xvfb when no
# display is set. Needs a build (build/release) and xvfb-run.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bin=${THINVOL_BIN:-build/release/thinvol}
mkdir -p docs/images
run() {
  if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then "$bin" "$@"
  else xvfb-run -a -s "-screen 0 1600x1000x24" "$bin" "$@"; fi
}
run desktop --demo scroll --size 720x620 --frames 4 -q \
  --screenshot-window docs/images/desktop_thin.png
run desktop --demo scroll --context --size 720x620 --frames 4 -q \
  --screenshot-window docs/images/desktop_context.png
