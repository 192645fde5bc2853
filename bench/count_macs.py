#!/usr/bin/env python3
"""Multiply-accumulates of a fused model's convolutions at its input size:
the FLOPs side of a speed estimate for a CPU this project cannot time (docs/results.md,
"aarch64 on paper"). Reads the TorchScript module that `agronav export` writes,
with Debian's python3-torch:

  build/bin/agronav export -o /tmp/default.pt
  /usr/bin/python3 bench/count_macs.py /tmp/default.pt [--size 320] [--top 8]

Counts the network as it is trained (the reference graph): the inference
kernels do less work where they fuse steps (ClassifiedUpStep convolves the
coarse map's part of the last up-step at the coarse resolution).
"""
import argparse

import torch


def conv_geometry(module):
    """(stride, padding, dilation) of each convolution, in the order they run."""
    geometry = []
    for node in torch.jit.freeze(module).graph.findAllNodes("aten::_convolution"):
        args = list(node.inputs())
        pair = lambda v: list(v) * 2 if len(v) == 1 else list(v)
        geometry.append([pair(args[k].toIValue()) for k in (3, 4, 5)])
    return geometry


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("module", help="a TorchScript file from `agronav export`")
    parser.add_argument("--size", type=int, default=320, help="square input side (the model's input: 320)")
    parser.add_argument("--top", type=int, default=8, help="list the N largest convolutions")
    args = parser.parse_args()
    module = torch.jit.load(args.module).eval()
    geometry = conv_geometry(module)
    with torch.no_grad(), torch.profiler.profile(record_shapes=True) as profile:
        module(torch.rand(1, 3, args.size, args.size))
    calls = [e for e in profile.events() if e.name == "aten::_convolution"]
    if len(calls) != len(geometry):
        raise SystemExit(f"{len(calls)} convolutions ran, {len(geometry)} in the graph: cannot pair them")
    rows = []
    for call, (stride, padding, dilation) in zip(calls, geometry):
        (n, c_in, h, w), (c_out, c_per_group, kh, kw) = call.input_shapes[0], call.input_shapes[1]
        ho = (h + 2 * padding[0] - dilation[0] * (kh - 1) - 1) // stride[0] + 1
        wo = (w + 2 * padding[1] - dilation[1] * (kw - 1) - 1) // stride[1] + 1
        rows.append((n * c_out * ho * wo * c_per_group * kh * kw, f"{c_in}x{h}x{w} -> {c_out}x{ho}x{wo}, {kh}x{kw}"))
    total = sum(m for m, _ in rows)
    print(f"{len(rows)} convolutions at {args.size}x{args.size}: {total / 1e6:.0f} MMAC ({2 * total / 1e9:.2f} GFLOP)")
    for macs, what in sorted(rows, reverse=True)[: args.top]:
        print(f"  {macs / 1e6:7.1f} MMAC  {what}")


if __name__ == "__main__":
    main()
