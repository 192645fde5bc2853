#!/usr/bin/env python3
"""Loads an `agronav export` TorchScript module with Debian's python3-torch
(torch.jit.load: no agronav), runs it on a raw float32 RGB input [1, 3, H, W]
in [0, 1] and compares both outputs with agronav's own for that input (raw
float32, written by tests/tools/export/torchscript_export_test.cpp after
agronav's inference form: folded norms, oneDNN, its own DHT kernel).

Usage: torchscript_check.py MODULE H W INPUT SEG SEG_SHAPE HOUGH HOUGH_SHAPE
  (shapes as 1x8x32x48)
Exit 0: both within 1e-4 relative (max abs error / max abs value); 1:
not; 77: no torch.
"""
import sys

try:
    import torch
except ImportError:
    print("python3-torch is not installed")
    sys.exit(77)


def raw(path, shape):
    dims = [int(d) for d in shape.split("x")]
    return torch.frombuffer(bytearray(open(path, "rb").read()), dtype=torch.float32).reshape(dims)


def main():
    module, h, w, x_path, seg_path, seg_shape, hough_path, hough_shape = sys.argv[1:9]
    m = torch.jit.load(module)
    x = raw(x_path, f"1x3x{h}x{w}")
    with torch.no_grad():
        seg, hough = m(x)
    ok = True
    for name, got, path, shape in (("seg", seg, seg_path, seg_shape), ("hough", hough, hough_path, hough_shape)):
        want = raw(path, shape)
        if tuple(got.shape) != tuple(want.shape):
            print(f"{name}: shape {tuple(got.shape)}, agronav {tuple(want.shape)}")
            ok = False
            continue
        error = ((got - want).abs().max() / want.abs().max()).item()
        print(f"{name}: relative error {error:.2e}")
        ok = ok and error < 1e-4
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
