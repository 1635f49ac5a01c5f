#!/usr/bin/env bash
# How well a study design recovers its planted thresholds: SEEDS simulated studies of
# PARTICIPANTS from CONFIG, each reported, then per condition the planted threshold and, for the
# group estimate (mean of the participants' thresholds) and the pooled fit: the mean estimate's
# bias and the spread between studies (both in % of the planted value) and how many of the 95 %
# intervals hold the planted value.
#   bash scripts/group-precision.sh [CONFIG=examples/study1-acceleration.toml] [SEEDS=20] [PARTICIPANTS=12] [BUILD=build]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
config=${1:-$here/examples/study1-acceleration.toml}
seeds=${2:-20}
participants=${3:-12}
build=${4:-build}
exe="$here/$build/ballistic"
[ -x "$exe" ] || { echo "no $exe: build first (bash scripts/build.sh $build)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for seed in $(seq 1 "$seeds"); do
  "$exe" simulate "$config" --participants "$participants" --seed "$seed" --out "$work/logs-$seed" > /dev/null
  "$exe" report "$work/logs-$seed" --out "$work/report-$seed" --bootstrap 200 > /dev/null
  printf '\rseed %d/%d' "$seed" "$seeds" >&2
done
printf '\r' >&2
/usr/bin/python3 - "$work" "$seeds" <<'PY'
import json, statistics, sys
work, seeds = sys.argv[1], int(sys.argv[2])
reports = [json.load(open(f"{work}/report-{s}/report.json")) for s in range(1, seeds + 1)]
print(f"{'condition':<14} {'planted':>9}   {'group: bias':>11} {'sd':>6} {'covered':>8}   {'pooled: bias':>12} {'sd':>6} {'covered':>8}")
for i, c in enumerate(reports[0]["conditions"]):
    planted = c["planted"]
    ref = -9.8 if c["unit"] == "m/s^2" else 0.0
    size = abs(planted - ref)
    row = f"{c['id']:<14} {planted:>9.3f}"
    for value, interval in (("group_mean", "group_ci"), ("threshold", "threshold_ci")):
        xs = [r["conditions"][i][value] for r in reports if r["conditions"][i][value] is not None]
        cis = [r["conditions"][i][interval] for r in reports]
        covered = sum(1 for lo, hi in cis if lo is not None and hi is not None and lo <= planted <= hi)
        bias = 100 * (statistics.mean(xs) - planted) / size
        sd = 100 * statistics.stdev(xs) / size
        row += f"   {bias:>+10.1f}% {sd:>5.1f}% {covered:>4d}/{len(reports):<3d}"
    print(row)
PY
