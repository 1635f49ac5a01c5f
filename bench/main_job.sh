#!/usr/bin/env bash
# The main job's two processes after the build, timed as a whole: `simulate` of study 1 (12
# participants) then `report` of its logs (pooled, per-participant and group fits with their
# intervals, tables and plots), RUNS times each (default 10), fresh folders every run. Prints each
# step's and the pair's median and range of wall time. Needs only bash, GNU time and python3.
# Usage: bench/main_job.sh [BUILD_DIR] [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build} runs=${2:-10}
[ -x "$build/ballistic" ] || { echo "main_job: no $build/ballistic; run scripts/build.sh first" >&2; exit 2; }
[[ $runs =~ ^[1-9][0-9]*$ ]] || { echo "main_job: RUNS must be a positive integer, not '$runs'" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "main_job: needs GNU time (apt-get install time)" >&2; exit 2; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for i in $(seq 1 "$runs"); do
  rm -rf "$dir/logs" "$dir/report"
  /usr/bin/time -f "%e" -a -o "$dir/simulate.times" "$build/ballistic" simulate examples/study1-acceleration.toml --participants 12 --out "$dir/logs" >/dev/null
  /usr/bin/time -f "%e" -a -o "$dir/report.times" "$build/ballistic" report "$dir/logs" --out "$dir/report" >/dev/null
done
/usr/bin/python3 - "$dir/simulate.times" "$dir/report.times" <<'PY'
import statistics, sys
sim = [float(x) for x in open(sys.argv[1]).read().split()]
rep = [float(x) for x in open(sys.argv[2]).read().split()]
both = [a + b for a, b in zip(sim, rep)]
for name, v in (("simulate", sim), ("report", rep), ("simulate + report", both)):
    print(f"{name:18s} median {statistics.median(v):.2f} s  range {min(v):.2f}-{max(v):.2f} s  ({len(v)} runs)")
PY
