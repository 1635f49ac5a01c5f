#!/usr/bin/env bash
# Every test: set up, build (natively, and the web client's C++ with emscripten), run the suite with CTest under a virtual X display (xvfb-run, Mesa's
# software OpenGL), then build and run it again with AddressSanitizer and
# UndefinedBehaviorSanitizer, then fuzz every reader for FUZZ_SECONDS (default 20) each.
# Xvfb runs with -noreset: by default it resets when its last client disconnects, and drops
# every connection that arrives during the reset, so a test's program opening its window just
# as another test's closed failed with "cannot initialise GLFW" (about one run in ten).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc)

bash scripts/build.sh build
bash scripts/build-web.sh build-web   # the participant client's C++ in WebAssembly; a test compares it with the native
(cd build && xvfb-run -a -s "-screen 0 1280x720x24 -noreset" ctest --output-on-failure -j "$jobs")

bash scripts/build.sh build-asan -DBALLISTIC_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
# Mesa and X keep allocations until exit: their leaks are suppressed, ours are not.
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS=print_stacktrace=1
(cd build-asan && xvfb-run -a -s "-screen 0 1280x720x24 -noreset" ctest --output-on-failure -j "$jobs")

# A fixed seed, so that what CI fuzzes is the same from run to run (FUZZ_SEED= for a random one).
FUZZ_SEED=${FUZZ_SEED-1} bash scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
