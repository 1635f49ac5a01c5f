#!/usr/bin/env bash
# Every screen a participant meets in `run`, one PNG each, so anyone can look at a whole session
# without sitting it: instructions, fixation, a jump frame as shown (blur, anti-aliasing), the
# prompts, a break, the pause, the end.
#   bash scripts/participant-screens.sh [CONFIG.toml] [OUT_DIR]
# Defaults: examples/study1-acceleration.toml into participant-screens/. Needs a build
# (bash scripts/build.sh build); runs headless under Xvfb when there is no display.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
config="${1:-$here/examples/study1-acceleration.toml}"
out="${2:-participant-screens}"
exe="${BALLISTIC_EXE:-$here/build/ballistic}"
if [[ -n "${DISPLAY:-}" ]]; then
  "$exe" screens "$config" --out "$out"
else
  xvfb-run -a -s "-screen 0 1280x720x24 -noreset" "$exe" screens "$config" --out "$out"
fi
