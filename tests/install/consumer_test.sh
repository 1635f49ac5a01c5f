#!/usr/bin/env bash
# Installs the build into a temporary prefix, then builds examples/consumer against the installed
# package alone (find_package(ballistic CONFIG REQUIRED), no path into the source or build tree)
# and runs it; also compiles a program with the pkg-config file, and runs the installed program.
# Usage: consumer_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 source=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
for f in include/ballistic/staircase.h include/ballistic/analysis/fit.h lib/libballistic_staircase.a \
         lib/cmake/ballistic/ballisticConfig.cmake lib/cmake/ballistic/ballisticConfigVersion.cmake \
         lib/pkgconfig/ballistic.pc bin/ballistic lib/ballistic/libballistic_drawing.so; do
  [[ -e "$tmp/prefix/$f" ]] || { echo "not installed: $f"; exit 1; }
done
# A copy of the example, so nothing of the source tree is in reach but the package.
cp -r "$source/examples/consumer" "$tmp/consumer"
cmake -S "$tmp/consumer" -B "$tmp/consumer-build" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$tmp/consumer-build" >/dev/null
out=$("$tmp/consumer-build/staircase_and_fit")
echo "$out"
[[ $out == *"150 trials; staircase estimate"*"fitted threshold at p = 0.794"* ]] || { echo "unexpected output"; exit 1; }
# The fitted threshold lies within 0.15 of the true one (0.543 for this observer).
fitted=$(sed -E 's/.*: ([0-9.]+); true ([0-9.]+)/\1 \2/' <<<"$out")
awk -v v="$fitted" 'BEGIN { split(v, a, " "); d = a[1] - a[2]; if (d < 0) d = -d; exit !(d < 0.15) }' || { echo "fit too far off: $fitted"; exit 1; }
# pkg-config: compile and link a program against the staircase library with its flags alone.
cat > "$tmp/pc.cpp" <<'CPP'
#include <ballistic/staircase.h>
int main() { ballistic::staircase::Staircase s({}); s.update(true); return s.trials() == 1 ? 0 : 1; }
CPP
PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig" c++ "$tmp/pc.cpp" -o "$tmp/pc" $(PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig" pkg-config --cflags --libs ballistic)
"$tmp/pc"
# The installed program runs, and finds its drawing library in lib/ballistic/.
"$tmp/prefix/bin/ballistic" --version >/dev/null
"$tmp/prefix/bin/ballistic" synth --out "$tmp/jumps" >/dev/null
"$tmp/prefix/bin/ballistic" render "$tmp/jumps/jump01.bvh" --out "$tmp/jump.png" >/dev/null  # under xvfb-run, as CTest is
[[ -s "$tmp/jump.png" ]] || { echo "the installed program rendered nothing"; exit 1; }
# The Python module, from the prefix's site-packages alone.
site=$(echo "$tmp"/prefix/lib/python3.*/site-packages)
[[ -d $site ]] || { echo "no site-packages under $tmp/prefix/lib"; exit 1; }
(cd "$tmp" && PYTHONPATH="$site" /usr/bin/python3 -c "import ballistic; assert ballistic.Staircase().level == 1.0")
echo "install, find_package, pkg-config, the installed program and Python module: ok"
