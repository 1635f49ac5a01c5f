#!/usr/bin/env bash
# Runs CMD beside a throwaway PostgreSQL 15 cluster: initdb into a temporary folder, a server on
# 127.0.0.1 at a free port (its Unix socket in that folder), a database `ballistic` whose URL is
# in BALLISTIC_POSTGRES_URL; afterwards, whatever CMD did, the server is stopped and the folder
# removed. Exits with CMD's status. As root the cluster runs as the postgres user (PostgreSQL
# refuses root); otherwise as the caller. Needs Debian's postgresql-15.
# Usage: scripts/with-postgres.sh CMD [ARGS...]
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: scripts/with-postgres.sh CMD [ARGS...]" >&2; exit 2; }
bin=/usr/lib/postgresql/15/bin
[ -x "$bin/initdb" ] || { echo "with-postgres: needs PostgreSQL 15 (apt-get install postgresql-15)" >&2; exit 2; }
as=()
dir=$(mktemp -d "${TMPDIR:-/tmp}/ballistic-pg.XXXXXX")
if [ "$(id -u)" = 0 ]; then
  as=(runuser -u postgres --)
  chown postgres: "$dir"
fi
# PostgreSQL's programs, as its user, from / (that user may not enter the caller's folder).
pg() { (cd / && "${as[@]}" "$@"); }
cleanup() {
  pg "$bin/pg_ctl" -D "$dir/data" -m immediate stop >/dev/null 2>&1 || true
  rm -rf "$dir"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
pg "$bin/initdb" -D "$dir/data" -U ballistic --auth=trust -E UTF8 --locale=C.UTF-8 >"$dir/initdb.log" 2>&1 ||
  { echo "with-postgres: initdb failed:" >&2; cat "$dir/initdb.log" >&2; exit 1; }
# A free port, found just before the server binds it: another process may take it in between,
# so a start that fails is tried again on another.
for attempt in 1 2 3; do
  port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  pg "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 60 \
    -o "-c listen_addresses=127.0.0.1 -p $port -k $dir -c max_connections=300" start >/dev/null && break
  [ "$attempt" -lt 3 ] || { echo "with-postgres: the server did not start:" >&2; cat "$dir/server.log" >&2; exit 1; }
done
pg "$bin/createdb" -h 127.0.0.1 -p "$port" -U ballistic ballistic
export BALLISTIC_POSTGRES_URL="postgresql://ballistic@127.0.0.1:$port/ballistic"
set +e
"$@"
status=$?
set -e
exit "$status"
