#!/usr/bin/env bash
# The main job on the built-in default: set up, build, simulate study 1 of the paper (12
# participants, the paper's observer, the built-in jumps) and report its thresholds beside the
# paper's Table 2. Everything goes to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh build
rm -rf out/study1
build/ballistic simulate examples/study1-acceleration.toml --participants 12 --out out/study1/logs
build/ballistic report out/study1/logs --out out/study1/report
echo "report: out/study1/report/report.md"
