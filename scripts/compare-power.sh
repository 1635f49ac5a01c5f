#!/usr/bin/env bash
# What the report's human-vs-sphere comparison finds, over many simulated studies: for each
# example (yes/no and 2AFC), SEEDS studies of PARTICIPANTS with the sphere's thresholds planted
# 1.5 times the human's, and SEEDS with none planted. Prints, per example:
#   planted 1.5: how often the ratio's 95 % interval covers the planted ratio, excludes 1, and
#                the ratio lies above 1; and per condition the z of the group thresholds' errors
#                (sum of (estimate - planted) over the root sum of their squared s.e.s);
#   none:        how often p (thresholds) < 0.05, and p (functions) and p (paired), for reference.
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
for example in ${EXAMPLES:-human-vs-sphere human-vs-sphere-yesno}; do
  for scale in 1.5 1.0; do
    sed "s/^sphere_threshold_scale = .*/sphere_threshold_scale = $scale/" "$here/examples/$example.toml" > "$work/study.toml"
    mkdir -p "$work/json-$example-$scale"
    for seed in $(seq 1 "$seeds"); do
      rm -rf "$work/logs" "$work/report"
      "$exe" simulate "$work/study.toml" --participants "$participants" --seed "$seed" --out "$work/logs" > /dev/null
      "$exe" report "$work/logs" --out "$work/report" --bootstrap 200 > /dev/null
      cp "$work/report/report.json" "$work/json-$example-$scale/$seed.json"
      printf '\r%s, sphere x%s: seed %d/%d' "$example" "$scale" "$seed" "$seeds" >&2
    done
    printf '\r' >&2
  done
  /usr/bin/python3 - "$work/json-$example-1.5" "$work/json-$example-1.0" "$example" <<'PY'
import json, math, pathlib, sys
planted_dir, null_dir, name = sys.argv[1:4]
def reports(d): return [json.loads(p.read_text()) for p in sorted(pathlib.Path(d).glob("*.json"))]
def magnitude(c, v): return abs(v - c["zero"]) if v is not None else None
with_effect, null = reports(planted_dir), reports(null_dir)
n = len(with_effect)
covers = excludes = above = 0
errors = {}
for r in with_effect:
    c = r["comparisons"][0]
    ka, kb = (next(k for k in r["conditions"] if k["id"] == c[x]) for x in ("a", "b"))
    planted = magnitude(kb, kb["planted"]) / magnitude(ka, ka["planted"])
    lo, hi = c["ratio_ci"]
    covers += lo is not None and lo <= planted <= hi
    excludes += lo is not None and (lo > 1 or hi < 1)
    above += c["ratio"] is not None and c["ratio"] > 1
    for k in (ka, kb):
        e, s = errors.setdefault(k["id"], [0.0, 0.0])
        if k["group_threshold"] is not None and k["group_se"] is not None:
            errors[k["id"]] = [e + magnitude(k, k["group_threshold"]) - magnitude(k, k["planted"]), s + k["group_se"] ** 2]
print(f"{name}, sphere thresholds x1.5 planted (ratio {planted:.3f}), {n} studies:")
print(f"  the ratio's interval covers it in {covers}/{n}, excludes 1 in {excludes}/{n}; the ratio lies above 1 in {above}/{n}")
for k, (e, s) in errors.items():
    print(f"  {k}: group thresholds' z = {e / math.sqrt(s) if s > 0 else float('nan'):+.2f} (mean error {e / n:+.4f})")
count = lambda key: sum((r["comparisons"][0][key] if r["comparisons"][0][key] is not None else 1) < 0.05 for r in null)
print(f"  none planted: p (thresholds) < 0.05 in {count('p_threshold')}/{len(null)}; "
      f"p (functions) in {count('p_lr')}/{len(null)}, p (paired) in {count('p_paired')}/{len(null)}")
PY
done
