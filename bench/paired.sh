#!/usr/bin/env bash
# Two builds of one Google Benchmark program, timed against each other on a machine whose speed
# swings (this project's swings by 20-50 % within minutes, so two runs minutes apart cannot show
# a 10 % change). It runs A and B alternately PAIRS times (A B, then B A, and so on, so a drift
# falls on both alike) and prints, per benchmark, each side's median time and the pairs' mean
# time ratio B/A with its spread: below 1, B is faster.
# Usage: bench/paired.sh A B [PAIRS=6] [FILTER=.]
#   e.g. bench/paired.sh old/bench_display build/bench_display 6 'sphere:0/blur:2/msaa:4/shadows:1/read:0'
# Without $DISPLAY, each run is wrapped in xvfb-run (bench_display needs a display).
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: bench/paired.sh A B [PAIRS=6] [FILTER=.]" >&2; exit 2; }
a=$1 b=$2 pairs=${3:-6} filter=${4:-.}
for exe in "$a" "$b"; do [ -x "$exe" ] || { echo "paired: $exe is not an executable" >&2; exit 2; }; done
[[ $pairs =~ ^[1-9][0-9]*$ ]] || { echo "paired: PAIRS must be a positive integer, not '$pairs'" >&2; exit 2; }
wrap=()
if [ -z "${DISPLAY:-}" ] && command -v xvfb-run >/dev/null; then wrap=(xvfb-run -a -s "-screen 0 1280x720x24 -noreset"); fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
run() {  # run EXE OUT
  "${wrap[@]}" "$1" --benchmark_filter="$filter" --benchmark_format=json --benchmark_out="$2" --benchmark_out_format=json > /dev/null 2>&1
  [ -s "$2" ] || { echo "paired: $1 ran no benchmark matching '$filter'" >&2; exit 1; }
}
for i in $(seq 1 "$pairs"); do
  if (( i % 2 )); then run "$a" "$dir/a-$i.json"; run "$b" "$dir/b-$i.json"; else run "$b" "$dir/b-$i.json"; run "$a" "$dir/a-$i.json"; fi
  printf '\rpair %d/%d' "$i" "$pairs" >&2
done
printf '\r' >&2
/usr/bin/python3 - "$dir" "$pairs" <<'PY'
import json, statistics, sys
folder, pairs = sys.argv[1], int(sys.argv[2])
def times(side, i):
    runs = json.load(open(f"{folder}/{side}-{i}.json"))["benchmarks"]
    return {r["name"]: r["real_time"] for r in runs if r.get("run_type", "iteration") == "iteration"}
a = [times("a", i) for i in range(1, pairs + 1)]
b = [times("b", i) for i in range(1, pairs + 1)]
names = [n for n in a[0] if all(n in x for x in a + b)]
if not names:
    sys.exit("paired: the two programs share no benchmark under this filter")
unit = json.load(open(f"{folder}/a-1.json"))["benchmarks"][0].get("time_unit", "ns")
print(f"{'benchmark':<50} {'A median':>12} {'B median':>12} {'B/A':>7} {'sd':>6}")
for n in names:
    ratios = [y[n] / x[n] for x, y in zip(a, b)]
    sd = statistics.stdev(ratios) if len(ratios) > 1 else float("nan")
    print(f"{n:<50} {statistics.median(x[n] for x in a):>10.4g}{unit:>2} {statistics.median(y[n] for y in b):>10.4g}{unit:>2} "
          f"{statistics.mean(ratios):>7.3f} {sd:>6.3f}")
print(f"({pairs} pairs; B/A: the mean over pairs of B's time over A's, below 1 B is faster; sd: the ratios' spread)")
PY
