#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ with Debian's clang into build-fuzz/ and runs each for
# SECONDS (default 20) from its seed corpus (fuzz/corpus/NAME, plus the test suite's own bad
# inputs) with its dictionary. Prints one line per harness: runs, coverage, corpus, crashes.
# What a harness finds is written to build-fuzz/findings/NAME/; the exit status is 1 if anything
# was found. Run scripts/setup.sh first (it installs clang).
# FUZZ_SEED=N fixes libFuzzer's seed (scripts/test.sh uses 1).
# Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
bash scripts/build.sh build-fuzz -DBALLISTIC_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
extra_seeds() {
  case "$1" in
    bvh) echo tests/data/malformed ;;
    config) echo "tests/data/configs examples" ;;
  esac
}
found=0 found_count=0
harnesses=(bvh config log_line manifest fit_tsv metric_tsv request)
for name in "${harnesses[@]}"; do
  corpus=build-fuzz/corpus/$name findings=build-fuzz/findings/$name
  mkdir -p "$corpus" "$findings"
  seeds=(fuzz/corpus/$name)
  for d in $(extra_seeds "$name") "tests/data/regressions/$name"; do [ -d "$d" ] && seeds+=("$d"); done
  log=build-fuzz/$name.log
  set +e
  "build-fuzz/fuzz_$name" "$corpus" "${seeds[@]}" -dict="fuzz/dict/$name.dict" -max_total_time="$seconds" \
    -max_len=4096 -malloc_limit_mb=64 -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
    ${FUZZ_SEED:+-seed=$FUZZ_SEED} -artifact_prefix="$findings/" >"$log" 2>&1
  status=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
  units=$(find "$corpus" -type f | wc -l)
  crashes=$(find "$findings" -type f | wc -l)
  printf 'fuzz %-11s %9s runs in %ss, coverage %5s, corpus %5s, findings %s\n' "$name" "${runs:-0}" "$seconds" "${cov:-0}" "$units" "$crashes"
  if [ "$status" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    found=1
    found_count=$((found_count + 1))
    grep -m 5 -E 'ERROR|SUMMARY|runtime error|out-of-memory' "$log" || tail -5 "$log"
  fi
done
echo "fuzz: $((${#harnesses[@]} - found_count)) passed, $found_count failed"
exit $found
