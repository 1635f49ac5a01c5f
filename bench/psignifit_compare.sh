#!/usr/bin/env bash
# Whole processes side by side: psignifit 2.5.6 (Debian's package) and `ballistic fit` on the same
# data (7 levels, 2AFC, cumulative Gaussian, lapse rate in [0, 0.06]), each with a 1000-sample
# parametric bootstrap with refits, then each fit alone (psignifit's #runs 0, ballistic's
# smallest bootstrap, 10); then `ballistic --version` alone. Times by hyperfine (mean of
# runs after warm-up), peak memory by GNU time. Needs the packages psignifit, hyperfine and time.
# Usage: bench/psignifit_compare.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
for tool in psignifit hyperfine /usr/bin/time; do
  command -v "$tool" >/dev/null || { echo "psignifit_compare: needs $tool (apt-get install psignifit hyperfine time)" >&2; exit 2; }
done
[ -x "$build/ballistic" ] || { echo "psignifit_compare: no $build/ballistic; run scripts/build.sh first" >&2; exit 2; }

dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
levels=(0.05 0.1 0.15 0.2 0.3 0.4 0.6)
correct=(15 17 21 25 28 29 30)
printf 'level\tk\tn\n' >"$dir/data.tsv"
: >"$dir/psignifit.dat"
for i in "${!levels[@]}"; do
  printf '%s\t%s\t30\n' "${levels[$i]}" "${correct[$i]}" >>"$dir/data.tsv"
  printf '%s\t%s\t30\n' "${levels[$i]}" "$(echo "scale=8; ${correct[$i]} / 30" | bc)" >>"$dir/psignifit.dat"
done
printf '#shape\tcumulative Gaussian\n#n_intervals\t2\n#runs\t1000\n#lambda_limits\t0 0.06\n' >"$dir/psignifit.prefs"
sed 's/^#runs\t1000/#runs\t0/' "$dir/psignifit.prefs" >"$dir/psignifit-alone.prefs"

psignifit_cmd="psignifit $dir/psignifit.dat $dir/psignifit.prefs"
ballistic_cmd="$build/ballistic fit $dir/data.tsv --task 2afc --bootstrap 1000"
psignifit_alone_cmd="psignifit $dir/psignifit.dat $dir/psignifit-alone.prefs"
ballistic_alone_cmd="$build/ballistic fit $dir/data.tsv --task 2afc --bootstrap 10"
version_cmd="$build/ballistic --version"
hyperfine -N -w 3 -r 30 --export-json "$dir/times.json" "$psignifit_cmd" "$ballistic_cmd" "$psignifit_alone_cmd" "$ballistic_alone_cmd" \
  "$version_cmd" >/dev/null 2>&1
peak() { /usr/bin/time -f "%M" "$@" 2>&1 >/dev/null | tail -1; }
/usr/bin/python3 - "$dir/times.json" "$(peak $psignifit_cmd)" "$(peak $ballistic_cmd)" "$(peak $psignifit_alone_cmd)" \
  "$(peak $ballistic_alone_cmd)" "$(peak $version_cmd)" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["results"]
peaks = sys.argv[2:]
names = ["psignifit 2.5.6, bootstrap 1000", "ballistic fit, bootstrap 1000", "psignifit 2.5.6, fit alone (#runs 0)",
         "ballistic fit, fit alone (--bootstrap 10)", "ballistic --version"]
print(f"{'whole process':44s} {'mean ms':>9s} {'sd':>6s} {'peak MiB':>9s}")
for name, r, kib in zip(names, runs, peaks):
    print(f"{name:44s} {1000 * r['mean']:9.1f} {1000 * r['stddev']:6.1f} {int(kib) / 1024:9.1f}")
print(f"ballistic fit / psignifit, bootstrap 1000: {runs[1]['mean'] / runs[0]['mean']:.2f}; fit alone: {runs[3]['mean'] / runs[2]['mean']:.2f}")
PY
