#!/usr/bin/env bash
# The whole normal suite N times (default 10) with `ctest -j 2`, while another process keeps
# one core busy: a test that depends on the machine's speed or load fails here. Prints each
# run's result and time, then how many passed; exits 1 unless all did.
#   bash scripts/stress-tests.sh [N] [BUILD]    (BUILD: default build, built first)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-10}
build=${2:-build}
bash scripts/build.sh "$build" > /dev/null
# One core kept busy for the whole run, stopped on any exit.
( while :; do :; done ) &
busy=$!
trap 'kill "$busy" 2> /dev/null || true' EXIT
passed=0
for i in $(seq 1 "$runs"); do
  start=$(date +%s)
  log=$(mktemp)
  if (cd "$build" && xvfb-run -a -s "-screen 0 1280x720x24 -noreset" ctest -j 2 --output-on-failure > "$log" 2>&1); then
    passed=$((passed + 1))
    echo "run $i: passed in $(( $(date +%s) - start )) s"
  else
    echo "run $i: FAILED in $(( $(date +%s) - start )) s:"
    grep -E "\(Failed\)|\(Timeout\)|\(SEGFAULT\)|\(Subprocess aborted\)" "$log" || tail -20 "$log"
  fi
  rm -f "$log"
done
echo "$passed of $runs runs passed"
[ "$passed" -eq "$runs" ]
