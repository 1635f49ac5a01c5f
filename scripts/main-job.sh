#!/usr/bin/env bash
# The main job on the built-in default: set up, build, write the built-in jumps, add a
# horizontal error to one, and print what `inspect` says of both. Output goes to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh build
mkdir -p out
build/ballistic synth --out out/jumps
build/ballistic perturb out/jumps/jump01.bvh --error horizontal --magnitude 0.2 --out out/jump01-horizontal+0.2.bvh
echo "--- source"
build/ballistic inspect out/jumps/jump01.bvh --json
echo "--- with a +0.2 m/s horizontal error"
build/ballistic inspect out/jump01-horizontal+0.2.bvh --json
