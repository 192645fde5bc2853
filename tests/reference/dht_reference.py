#!/usr/bin/env python3
"""Independent reference for the Deep Hough Transform's voting table
(algorithms.md sections 1.2-1.3).

Written from the description, apart from the C++ code, with numpy float32
arithmetic: angles accumulated in float32, cos and sin of the float32 angle
divided by the float32 irho, x * c and y * s rounded to float32 each, their
float32 sum rounded half away from zero. For each shape it writes the number
of pixels voting into every (angle, rho) bin (the column sums of the voting
matrix A, i.e. the transform of an all-ones map) to tests/data/dht_cases.txt,
which deep_hough_test.cpp compares bin for bin.

numpy's float32 cos/sin may differ from the C library's in the last bit; a
difference would move a pixel only at an exact .5 tie, so the test allows a
few such bins. Run: /usr/bin/python3 tests/reference/dht_reference.py
"""
import math
import os

import numpy as np

SHAPES = [  # (height, width, numangle, numrho): the reference's levels at 400x400, and odd shapes
    (100, 100, 100, 100),
    (50, 50, 100, 50),
    (25, 25, 100, 25),
    (13, 13, 100, 12),
    (13, 21, 37, 19),
]


def vote_counts(h, w, numangle, numrho):
    diagonal = int(math.sqrt(h * h + w * w) + 1)
    irho = np.float32(diagonal) / np.float32(numrho - 1)
    dtheta = np.float32(math.pi / numangle)
    xs = (np.arange(w) - w // 2).astype(np.float32)
    ys = (np.arange(h) - h // 2).astype(np.float32)
    counts = np.zeros((numangle, numrho), dtype=np.int64)
    angle = np.float32(0)
    for k in range(numangle):
        c = np.float32(np.cos(angle)) / irho
        s = np.float32(np.sin(angle)) / irho
        v = (xs[None, :] * c).astype(np.float32) + (ys[:, None] * s).astype(np.float32)
        v = v.astype(np.float32)
        rounded = np.where(v >= 0, np.floor(v + np.float32(0.5)), np.ceil(v - np.float32(0.5)))  # half away from zero
        bins = rounded.astype(np.int64) + numrho // 2
        assert bins.min() >= 0 and bins.max() < numrho
        counts[k] = np.bincount(bins.ravel(), minlength=numrho)
        angle = np.float32(angle + dtheta)
    return counts


def main():
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "dht_cases.txt")
    with open(out, "w") as f:
        f.write("# H W numangle numrho, then numangle rows of numrho vote counts (dht_reference.py)\n")
        for h, w, a, r in SHAPES:
            f.write(f"{h} {w} {a} {r}\n")
            for row in vote_counts(h, w, a, r):
                f.write(" ".join(str(int(v)) for v in row) + "\n")
    print(out)


if __name__ == "__main__":
    main()
