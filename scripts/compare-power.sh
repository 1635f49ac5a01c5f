#!/usr/bin/env bash
# How often the report's human-vs-sphere comparison finds a difference: for each example
# (yes/no and 2AFC), SEEDS simulated studies of PARTICIPANTS with the sphere's thresholds planted
# 1.5 times the human's, and SEEDS with none planted; prints how many gave p (LR) < 0.05, and
# p (paired) < 0.05, of each.
#   bash scripts/compare-power.sh [SEEDS=20] [PARTICIPANTS=12] [BUILD=build]
set -euo pipefail
seeds=${1:-20}
participants=${2:-12}
build=${3:-build}
here=$(cd "$(dirname "$0")/.." && pwd)
exe="$here/$build/ballistic"
[ -x "$exe" ] || { echo "no $exe: build first (bash scripts/build.sh $build)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for example in human-vs-sphere-yesno human-vs-sphere; do
  for scale in 1.5 1.0; do
    sed "s/^sphere_threshold_scale = .*/sphere_threshold_scale = $scale/" "$here/examples/$example.toml" > "$work/study.toml"
    lr=0 paired=0
    for seed in $(seq 1 "$seeds"); do
      rm -rf "$work/logs" "$work/report"
      "$exe" simulate "$work/study.toml" --participants "$participants" --seed "$seed" --out "$work/logs" > /dev/null
      "$exe" report "$work/logs" --out "$work/report" --bootstrap 200 > /dev/null
      read -r a b < <(/usr/bin/python3 -c "import json, sys; c = json.load(open(sys.argv[1]))['comparisons'][0]; \
print(int((c['p_lr'] or 1) < 0.05), int((c['p_paired'] or 1) < 0.05))" "$work/report/report.json")
      lr=$((lr + a)) paired=$((paired + b))
      printf '\r%s, sphere x%s: seed %d/%d' "$example" "$scale" "$seed" "$seeds" >&2
    done
    printf '\r%-24s sphere thresholds x%s: p (LR) < 0.05 in %2d of %d, p (paired) < 0.05 in %2d of %d\n' \
      "$example" "$scale" "$lr" "$seeds" "$paired" "$seeds"
  done
done
