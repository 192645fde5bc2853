#!/usr/bin/env python3
"""Independent reference for the line geometry (algorithms.md sections 1.5-1.7).

Written from the reference's formulas, apart from the C++ code; it
writes tests/data/geometry_cases.txt, which geometry_test.cpp checks bin for
bin and pixel for pixel. Run: /usr/bin/python3 tests/reference/geometry_reference.py

Scalar trigonometry goes through `math` (the C library, as in C++): numpy's
vectorized tan/arctan may differ in the last bit, which flips a truncation
when a border coordinate lands on an integer. Rounding is Python's round(),
half to even like np.round.
"""
import math
import os

import numpy as np


def boundary_points(y, x, angle, H, W):
    if angle == -math.pi / 2:
        return (x, 0), (x, H - 1)
    if angle == 0.0:
        return (0, y), (W - 1, y)
    k = math.tan(angle)
    found = []
    v = y - k * x
    if 0 <= v < H:
        found.append((0, int(v)))
    v = k * (W - 1) + y - k * x
    if 0 <= v < H:
        found.append((W - 1, int(v)))
    v = x - y / k
    if 0 <= v < W:
        found.append((int(v), 0))
    v = x - y / k + (H - 1) / k
    if 0 <= v < W:
        found.append((int(v), H - 1))
    if not found:
        return None
    p1, p2 = found[0], None
    for c in found[1:]:
        if c != p1:
            p2 = c
            break
    return p1, (p2 if p2 is not None else p1)


def reverse_mapping(ti, ri, nA, nR, H, W):
    irho = int(math.sqrt(H * H + W * W) + 1) / (nR - 1)
    th = ti * (math.pi / nA)
    r = ri - nR // 2
    c, s = math.cos(th) / irho, math.sin(th) / irho
    if s == 0:
        x = int(round(r / c + W / 2))
        return None if not 0 <= x < W else (0, x, H - 1, x)
    a = math.atan(-c / s)
    y = int(round(r / s + W * c / s / 2 + H / 2))
    pts = boundary_points(y, 0, a, H, W)
    if pts is None:
        return None
    (x1, y1), (x2, y2) = pts
    return (y1, x1, y2, x2)


def line_to_bin(y0, x0, y1, x1, nA, nR, H, W):
    irho = int(math.sqrt(H * H + W * W) + 1) / (nR - 1)
    if x0 == x1:
        phi = -math.pi / 2
        r = x0 - W / 2
    else:
        phi = math.atan((y0 - y1) / (x0 - x1))
        k = math.tan(phi)
        r = ((y0 - H / 2) - k * (x0 - W / 2)) / math.sqrt(1 + k * k)
    theta = phi + math.pi / 2
    rho_idx = int(round(r / irho)) + int(nR / 2)
    theta_idx = int(round(theta / (math.pi / nA)))
    return min(theta_idx, nA - 1), rho_idx


def rescale(y1, x1, y2, x2, h, w, H=400, W=400):
    y1, y2 = int(round(y1 * h / H)), int(round(y2 * h / H))
    x1, x2 = int(round(x1 * w / W)), int(round(x2 * w / W))
    angle = -math.pi / 2 if x1 == x2 else math.atan((y1 - y2) / (x1 - x2))
    pts = boundary_points(y1, x1, angle, h, w)
    if pts is None:
        return None
    (a, b), (c, d) = pts
    return (b, a, d, c)


def main():
    rng = np.random.default_rng(1997)
    out = []
    for _ in range(300):
        ti = float(rng.integers(0, 100)) if rng.random() < 0.3 else round(float(rng.uniform(0, 99)), 3)
        ri = float(rng.integers(1, 100)) if rng.random() < 0.3 else round(float(rng.uniform(1, 99)), 3)
        res = reverse_mapping(ti, ri, 100, 100, 400, 400)
        out.append("bin2line %r %r %s" % (ti, ri, "none" if res is None else " ".join(map(str, res))))
        if res is not None and res[:2] != res[2:]:
            t, r = line_to_bin(*res, 100, 100, 400, 400)
            out.append("line2bin %d %d %d %d %d %d" % (res + (t, r)))
            h, w = int(rng.integers(120, 1300)), int(rng.integers(120, 1300))
            sc = rescale(*res, h, w)
            out.append("rescale %d %d %d %d %d %d %s" % (res + (h, w, "none" if sc is None else " ".join(map(str, sc)))))
    path = os.path.join(os.path.dirname(__file__), "..", "data", "geometry_cases.txt")
    with open(path, "w") as f:
        f.write("# made by tests/reference/geometry_reference.py; (y1 x1 y2 x2) endpoints, 400x400, 100x100 bins\n")
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
