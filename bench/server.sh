#!/usr/bin/env bash
# The study server under 200 concurrent simulated participants, on SQLite and on PostgreSQL (a
# throwaway cluster, scripts/with-postgres.sh), synchronous commits on in both. Prints, per
# database and load, the median and 99th percentile of answer + next trial (one PUT, timed by the
# participant) and the answers per second. Two loads: PACE s from one of a participant's trials
# to the next (default 0.4: 500 answers/s offered; people take about 3 s), and every participant
# as fast as it can (saturation). The participants share the machine's cores with the server.
# Usage: bench/server.sh [BUILD_DIR] [PACE]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
pace=${2:-0.4}
exe=$PWD/$build/ballistic
config=$PWD/examples/human-vs-sphere.toml

# serve on DB until the participants of one load are done; prints their figures.
one_load() {  # DB LABEL PACE
  local port log pid
  port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  log=$(mktemp)
  "$exe" serve "$config" --db "$1" --listen "127.0.0.1:$port" >"$log" 2>&1 &
  pid=$!
  for _ in $(seq 200); do grep -q serving "$log" && break; sleep 0.05; done
  printf '%-10s pace %-4s ' "$2" "$3"
  "$exe" participate "http://127.0.0.1:$port" --participants 200 --pace "$3" | tail -1 || { kill "$pid"; exit 1; }  # no server left behind
  kill "$pid"
  wait "$pid" || true
  rm -f "$log"
}

if [ "${BENCH_POSTGRES:-}" = 1 ]; then  # inside with-postgres.sh: one load, then a fresh database for the next
  for load in "$pace" 0; do
    one_load "$BALLISTIC_POSTGRES_URL" PostgreSQL "$load"
    psql -q "$BALLISTIC_POSTGRES_URL" -c "DROP TABLE trials; DROP TABLE sessions; DROP TABLE schema_version"
  done
  exit 0
fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for load in "$pace" 0; do
  one_load "$dir/bench-$load.sqlite" SQLite "$load"
done
BENCH_POSTGRES=1 bash scripts/with-postgres.sh bash bench/server.sh "$build" "$pace"
