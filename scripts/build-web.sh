#!/usr/bin/env bash
# Builds the participant client's C++ to WebAssembly with Debian's emscripten into build-web/
# (or the folder given). Issue 32, first step: core and stimulus, and stimulus_check.js.
# This machine's node may not be Debian's (nodesource's node 20 does not look in
# /usr/share/nodejs, where Debian's emscripten finds acorn): NODE_PATH points there.
# Usage: scripts/build-web.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build-web}
export NODE_PATH=/usr/share/nodejs${NODE_PATH:+:$NODE_PATH}
command -v emcmake >/dev/null || { echo "build-web: needs emscripten (apt-get install emscripten)" >&2; exit 2; }
emcmake cmake -S web -B "$dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$dir" -j "$(nproc)"
