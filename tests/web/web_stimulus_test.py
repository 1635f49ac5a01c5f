#!/usr/bin/python3
"""The appendix routines in WebAssembly give the native motion (issue 32, first step).

Usage: web_stimulus_test.py NATIVE_CHECK WEB_CHECK_JS
Each trial's motion (built-in jump, error variety, value) from the native stimulus_check and
from the emscripten build under node: the same frames and channels, every value within 1e-6
(metres, degrees). They are not bit-identical: emscripten's libm (musl) and glibc's differ in
last bits, measured at most 1.8e-8 here.
"""
import os
import subprocess
import sys

TRIALS = [("3", "vertical", "0.35"), ("1", "horizontal", "0.5"), ("5", "gravity", "-12"), ("7", "composite", "0.3")]


def values(cmd):
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.split()
    return (int(out[0]), int(out[1])), [float(v) for v in out[2:]]


def main():
    native, web = sys.argv[1], sys.argv[2]
    assert os.path.exists(web), f"{web} is missing: scripts/build-web.sh builds it (scripts/test.sh does, before the tests)"
    for trial in TRIALS:
        shape_n, n = values([native, *trial])
        shape_w, w = values(["node", "--no-experimental-fetch", web, *trial])
        assert shape_n == shape_w, f"{trial}: {shape_n} frames x channels natively, {shape_w} in the web build"
        worst = max(abs(a - b) for a, b in zip(n, w))
        assert worst <= 1e-6, f"{trial}: values differ by up to {worst}"
        print(f"{' '.join(trial)}: {shape_n[0]} frames x {shape_n[1]} channels, largest difference {worst:.2e}")


if __name__ == "__main__":
    main()
