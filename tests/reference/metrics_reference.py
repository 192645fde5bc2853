#!/usr/bin/env python3
"""Independent reference for the metrics (algorithms.md, section 5).

numpy for the arithmetic and scipy's linear_sum_assignment for the matching,
written apart from the C++ code. Writes tests/data/metrics_cases.json: random
and hand-made cases with the expected numbers; metrics_test.cpp must agree to
1e-6. Run: /usr/bin/python3 tests/reference/metrics_reference.py
"""
import json
import math
import os

import numpy as np
from scipy.optimize import linear_sum_assignment

TAUS = [k / 100.0 for k in range(1, 100)]


def direction(l):
    x1, y1, x2, y2 = l
    return -math.pi / 2 if x1 == x2 else math.atan((y1 - y2) / (x1 - x2))


def ea(a, b, h, w):
    d = abs(direction(a) - direction(b))
    s_theta = max(0.0, 1 - min(d, math.pi - d) / (math.pi / 2))
    ma = np.array([(a[0] + a[2]) / 2, (a[1] + a[3]) / 2])
    mb = np.array([(b[0] + b[2]) / 2, (b[1] + b[3]) / 2])
    s_d = max(0.0, 1 - np.linalg.norm(ma - mb) / max(h, w))
    return (s_theta * s_d) ** 2


def to400(l, h, w):
    return [l[0] * 400.0 / w, l[1] * 400.0 / h, l[2] * 400.0 / w, l[3] * 400.0 / h]


def image_counts(pred, gt, h, w, frame400):
    pred = [l for l in pred if not (l[0] == l[2] and l[1] == l[3])]
    gt = [l for l in gt if not (l[0] == l[2] and l[1] == l[3])]
    if frame400:
        pred = [to400(l, h, w) for l in pred]
        gt = [to400(l, h, w) for l in gt]
        h = w = 400
    tp, fp, fn = [], [], []
    for tau in TAUS:
        if pred and gt:
            m = np.array([[1 if ea(p, g, h, w) >= tau else 0 for g in gt] for p in pred])
            rows, cols = linear_sum_assignment(-m)
            t = int(m[rows, cols].sum())
        else:
            t = 0
        tp.append(t)
        fp.append(len(pred) - t)
        fn.append(len(gt) - t)
    return np.array(tp), np.array(fp), np.array(fn)


def line_metrics(images, frame400):
    tp = fp = fn = 0
    for im in images:
        a, b, c = image_counts(im["pred"], im["gt"], im["h"], im["w"], frame400)
        tp, fp, fn = tp + a, fp + b, fn + c
    with np.errstate(invalid="ignore", divide="ignore"):
        p = np.where(tp + fp > 0, tp / np.maximum(tp + fp, 1), 0.0)
        r = np.where(tp + fn > 0, tp / np.maximum(tp + fn, 1), 0.0)
    f = 2 * p * r / (p + r + 1e-6)
    return {"tp": tp.tolist(), "fp": fp.tolist(), "fn": fn.tolist(), "mean_precision": float(p.mean()),
            "mean_recall": float(r.mean()), "mean_f": float(f.mean()), "f_at_95": float(f[94])}


def random_line(rng, h, w):
    # Border-to-border-ish segments with some exact repeats of integers.
    return [float(rng.integers(0, w)), float(rng.integers(0, h)), float(rng.integers(0, w)), float(rng.integers(0, h))]


def line_cases(rng):
    cases = []
    for case in range(6):
        images = []
        for _ in range(int(rng.integers(3, 12))):
            h, w = int(rng.integers(100, 700)), int(rng.integers(100, 900))
            gt = [random_line(rng, h, w) for _ in range(int(rng.integers(0, 5)))]
            pred = []
            for g in gt:  # noisy copies of the truth, so that matches happen
                if rng.random() < 0.8:
                    pred.append([v + float(rng.normal(0, 15)) for v in g])
            pred += [random_line(rng, h, w) for _ in range(int(rng.integers(0, 3)))]
            if rng.random() < 0.2:
                pred.append([5.0, 5.0, 5.0, 5.0])  # degenerate: dropped
            images.append({"h": h, "w": w, "pred": pred, "gt": gt})
        frame400 = bool(case % 2)
        cases.append({"frame400": frame400, "images": images, "expected": line_metrics(images, frame400)})
    # Hand-made: one image, one exact hit and one miss.
    images = [{"h": 400, "w": 400, "pred": [[0, 100, 399, 100], [200, 0, 200, 399]], "gt": [[0, 100, 399, 100]]}]
    cases.append({"frame400": True, "images": images, "expected": line_metrics(images, True)})
    return cases


def seg_cases(rng):
    cases = []
    for _ in range(4):
        n = int(rng.integers(2, 6))
        images = []
        for _ in range(int(rng.integers(1, 4))):
            h, w = int(rng.integers(3, 12)), int(rng.integers(3, 12))
            label = rng.integers(0, n, size=(h, w))
            label[rng.random((h, w)) < 0.15] = 255
            pred = np.where(rng.random((h, w)) < 0.6, label, rng.integers(0, n, size=(h, w)))
            pred[label == 255] = rng.integers(0, n, size=int((label == 255).sum()))
            images.append({"h": h, "w": w, "label": label.ravel().tolist(), "pred": pred.ravel().tolist()})
        cm = np.zeros((n, n), dtype=np.int64)
        for im in images:
            lab, pr = np.array(im["label"]), np.array(im["pred"])
            keep = lab != 255
            np.add.at(cm, (lab[keep], pr[keep]), 1)
        tp = np.diag(cm)
        union = cm.sum(0) + cm.sum(1) - tp
        with np.errstate(invalid="ignore", divide="ignore"):
            iou = tp / union
        cases.append({"classes": n, "images": images,
                      "iou": [None if math.isnan(v) else float(v) for v in iou],
                      "miou": float(np.nanmean(iou)), "accuracy": float(tp.sum() / cm.sum())})
    return cases


def summary_cases(rng):
    cases = []
    for size in (1, 2, 7, 40):
        values = rng.normal(0, 10, size).tolist()
        a = np.abs(np.array(values))
        cases.append({"values": values, "median": float(np.median(a)), "mean": float(a.mean()),
                      "p95": float(np.percentile(a, 95))})
    return cases


def main():
    rng = np.random.default_rng(2023)
    out = {"lines": line_cases(rng), "segmentation": seg_cases(rng), "summary": summary_cases(rng)}
    path = os.path.join(os.path.dirname(__file__), "..", "data", "metrics_cases.json")
    with open(path, "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main()
