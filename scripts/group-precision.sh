#!/usr/bin/env bash
# How well a study design recovers its planted thresholds: SEEDS simulated studies of
# PARTICIPANTS from CONFIG, each reported, then per condition the planted threshold and, for the
# group threshold (the shared fit, report.json's group_threshold), the mean of the participants'
# thresholds (the paper's way) and the pooled fit: the mean estimate's bias and the spread
# between studies (both in % of the planted value) and how many of the 95 % intervals hold the
# planted value; last, the group's mean jackknife and design standard errors beside its spread.
# CRITERION_SPREAD, when given, gives every simulated participant their own criterion. With 40
# seeds or more it adds each block of 20 seeds (what issue 11 judges) for the group threshold.
#   bash scripts/group-precision.sh [CONFIG=examples/study1-acceleration.toml] [SEEDS=20] [PARTICIPANTS=12] [BUILD=build] [CRITERION_SPREAD]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
config=${1:-$here/examples/study1-acceleration.toml}
seeds=${2:-20}
participants=${3:-12}
build=${4:-build}
spread=${5:-}
exe="$here/$build/ballistic"
[ -x "$exe" ] || { echo "no $exe: build first (bash scripts/build.sh $build)" >&2; exit 1; }
[ -f "$config" ] || { echo "no config $config" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ -n "$spread" ]; then
  grep -q '^\[simulation\]' "$config" || { echo "$config: no [simulation] table to add criterion_spread to" >&2; exit 1; }
  sed "s/^\[simulation\]$/[simulation]\ncriterion_spread = $spread/" "$config" > "$work/config.toml"
  config="$work/config.toml"
fi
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
estimates = (("group", "group_threshold", "group_threshold_ci"), ("mean", "group_mean", "group_ci"), ("pooled", "threshold", "threshold_ci"))
def zero(c): return -9.8 if c["unit"] == "m/s^2" else 0.0
def magnitudes(rs, i, value):  # condition i's estimates as error magnitudes, over reports rs
    return [abs(r["conditions"][i][value] - zero(r["conditions"][i])) for r in rs if r["conditions"][i][value] is not None]
def covered(rs, i, interval, planted):  # how many of those reports' intervals hold the planted value
    return sum(1 for r in rs if None not in r["conditions"][i][interval] and
               r["conditions"][i][interval][0] <= planted <= r["conditions"][i][interval][1])
print(f"{'':<9} {'':>8}" + "".join(f"   {name + ': bias':>13} {'sd':>5} {'covered':>7}" for name, _, _ in estimates) +
      f"   {'group sd':>8} {'se':>6} {'design':>6}")
for i, c in enumerate(reports[0]["conditions"]):
    planted = c["planted"]
    size = abs(planted - zero(c))
    row = f"{c['id']:<9} {planted:>8.3f}"
    for _, value, interval in estimates:
        xs = magnitudes(reports, i, value)
        bias = 100 * (statistics.mean(xs) - size) / size
        sd = 100 * statistics.stdev(xs) / size
        row += f"   {bias:>+12.1f}% {sd:>4.1f}% {covered(reports, i, interval, planted):>3d}/{len(reports):<3d}"
    g = [r["conditions"][i]["group_threshold"] for r in reports if r["conditions"][i]["group_threshold"] is not None]
    se = [r["conditions"][i]["group_se"] for r in reports if r["conditions"][i]["group_se"] is not None]
    design = [r["conditions"][i]["group_design_se"] for r in reports if r["conditions"][i]["group_design_se"] is not None]
    row += f"   {100 * statistics.stdev(g) / size:>7.1f}% {100 * statistics.mean(se) / size:>5.1f}% {100 * statistics.mean(design) / size:>5.1f}%"
    print(row)
print("(bias and sd in % of the planted magnitude; se: the mean jackknife s.e.; design: the mean s.e. the design promised)")
if seeds >= 40:
    # Issue 11's Done 1 judges a block of 20 seeds: how each block of 20 fares, since a mean of 20
    # studies with a spread of 15 % is itself uncertain by 15 / sqrt(20) = 3.4 %.
    print("\ngroup threshold, by block of 20 seeds: bias / covered")
    for i, c in enumerate(reports[0]["conditions"]):
        planted = c["planted"]
        size = abs(planted - zero(c))
        row = f"{c['id']:<9}"
        for start in range(0, seeds - 19, 20):
            block = reports[start:start + 20]
            bias = 100 * (statistics.mean(magnitudes(block, i, "group_threshold")) - size) / size
            row += f"   {start + 1}-{start + 20}: {bias:+5.1f}% {covered(block, i, 'group_threshold_ci', planted):>2d}/20"
        print(row)
PY
