#!/usr/bin/env bash
# The program without its drawing and server libraries: the commands that draw nothing work, and
# do not link OpenImageIO, GLFW or OpenGL, nor cpp-httplib, OpenSSL, SQLite or libpq; a command
# that draws or serves says which library it needs.
# Usage: without_drawing_test.sh PATH_TO_BALLISTIC
set -euo pipefail
program=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cp "$program" "$dir/ballistic"   # alone: no libballistic_drawing.so or libballistic_server.so beside it
fail() { echo "FAIL: $*" >&2; exit 1; }

needed=$(readelf -d "$dir/ballistic" | grep NEEDED || true)
drawing_libraries='libOpenImageIO|libglfw|libepoxy|libGL[.X]|libOpenGL|libX11|libopencv'
if grep -Eq "$drawing_libraries" <<<"$needed"; then
  fail "the program links a drawing library: $(grep -E "$drawing_libraries" <<<"$needed" | tr -s ' ')"
fi

server_libraries='libcpp-httplib|libssl|libcrypto|libsqlite3|libpq'
if grep -Eq "$server_libraries" <<<"$needed"; then
  fail "the program links a server library: $(grep -E "$server_libraries" <<<"$needed" | tr -s ' ')"
fi

[ "$("$dir/ballistic" --version)" != "" ] || fail "--version printed nothing"
"$dir/ballistic" synth --out "$dir/jumps" >/dev/null || fail "synth"
"$dir/ballistic" inspect "$dir/jumps/jump01.bvh" >/dev/null || fail "inspect"
printf 'level\tk\tn\n0.05\t15\t30\n0.1\t17\t30\n0.2\t25\t30\n0.4\t29\t30\n' >"$dir/data.tsv"
"$dir/ballistic" fit "$dir/data.tsv" --task 2afc --bootstrap 50 >/dev/null || fail "fit without --plot"

set +e
message=$("$dir/ballistic" render "$dir/jumps/jump01.bvh" --out "$dir/x.png" 2>&1)
status=$?
set -e
[ "$status" -eq 1 ] || fail "render without the drawing library exited $status"
grep -q "drawing needs libballistic_drawing.so" <<<"$message" || fail "render's message: $message"
[ ! -e "$dir/x.png" ] || fail "render wrote a PNG without the drawing library"
set +e
message=$("$dir/ballistic" serve "$dir/nothing.toml" 2>&1)
status=$?
set -e
[ "$status" -eq 1 ] || fail "serve without the server library exited $status"
grep -q "serve needs libballistic_server.so" <<<"$message" || fail "serve's message: $message"
echo "ok: $(wc -l <<<"$needed") shared libraries needed, none for drawing or serving"
