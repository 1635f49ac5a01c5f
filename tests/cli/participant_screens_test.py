"""scripts/participant-screens.sh: one PNG per screen a participant meets, none blank, no two alike.

Run by CTest under Xvfb: participant_screens_test.py SOURCE_DIR (BALLISTIC_EXE in the environment).
"""
import os
import subprocess
import sys
import tempfile
import zlib
from pathlib import Path

import numpy as np


def read_png(path):
    """8-bit RGB or RGBA PNG as an H x W x 3 array (the five row filters of the PNG standard)."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat = 8, b""
    while pos < len(data):
        length = int.from_bytes(data[pos:pos + 4], "big")
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height = int.from_bytes(body[0:4], "big"), int.from_bytes(body[4:8], "big")
            depth, colour = body[8], body[9]
            assert depth == 8 and colour in (2, 6), f"{path}: bit depth {depth}, colour type {colour}"
        elif kind == b"IDAT":
            idat += body
    channels = 3 if colour == 2 else 4
    stride = width * channels
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(height, stride + 1)
    out = np.zeros((height, stride), np.int64)
    prev = np.zeros(stride, np.int64)
    for y in range(height):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int64)
        if f == 0:
            row = line
        elif f == 2:
            row = (line + prev) % 256
        else:
            row = np.zeros(stride, np.int64)
            for x in range(stride):
                a = row[x - channels] if x >= channels else 0
                b, c = prev[x], prev[x - channels] if x >= channels else 0
                if f == 1:
                    p = a
                elif f == 3:
                    p = (a + b) // 2
                else:
                    e = a + b - c
                    pa, pb, pc = abs(e - a), abs(e - b), abs(e - c)
                    p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                row[x] = (line[x] + p) % 256
        out[y] = row
        prev = row
    return out.reshape(height, width, channels)[:, :, :3]


def main():
    source = Path(sys.argv[1])
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "screens"
        subprocess.run(["bash", source / "scripts" / "participant-screens.sh",
                        source / "tests" / "data" / "configs" / "screens.toml", out], check=True)
        names = sorted(p.name for p in out.glob("*.png"))
        expected = ["welcome", "practice", "fixation", "jump", "sphere", "answer", "confidence-error", "confidence-no-error",
                    "feedback-right", "feedback-wrong", "test", "break", "pause", "quit", "end"]
        assert names == [f"{i + 1:02d}-{n}.png" for i, n in enumerate(expected)], names
        images = {n: read_png(out / n) for n in names}
        for n, img in images.items():
            assert img.shape == (240, 400, 3), (n, img.shape)
            # Not blank: more than one colour, and a real share of pixels off the most common one.
            flat = img.reshape(-1, 3)
            values, counts = np.unique(flat, axis=0, return_counts=True)
            assert len(values) > 1 and counts.max() < 0.999 * len(flat), f"{n} is blank"
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                differ = np.any(images[a] != images[b], axis=2).mean()
                assert differ > 0.001, f"{a} and {b} are alike ({differ:.4%} of pixels differ)"
        # The jump frame is a scene (sky above, ground below), the sphere frame the same scene.
        jump = images[next(n for n in names if n.endswith("-jump.png"))]
        assert jump[5, :, 2].mean() > jump[5, :, 1].mean(), "no sky at the top of the jump frame"
        assert jump[-5, :, 1].mean() > jump[-5, :, 2].mean(), "no ground at the bottom of the jump frame"
    print(f"{len(names)} screens, none blank, no two alike")


if __name__ == "__main__":
    main()
