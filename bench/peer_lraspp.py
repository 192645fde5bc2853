#!/usr/bin/env python3
"""Python peer for `agronav bench seg`: torchvision's lraspp_mobilenet_v3_large
in eager mode with Debian's python3-torch, same input size and threads, and
the ratio of agronav's MobileNetV3-Large LR-ASPP time to it.

  /usr/bin/python3 bench/peer_lraspp.py --agronav build/bin/agronav --threads 2

The two networks are not the same: agronav follows the Agronav reference
(mmsegmentation's LR-ASPP, output stride 8, head at 1/2 resolution), torchvision's
works at stride 16 with a lighter head. Both have random weights (no
downloads); speed does not depend on the values.
"""
import argparse
import re
import statistics
import subprocess
import time

import torch
from torchvision.models.segmentation import lraspp_mobilenet_v3_large


def peer_ms(threads, repeats, height, width):
    torch.set_num_threads(threads)
    net = lraspp_mobilenet_v3_large(weights=None, weights_backbone=None, num_classes=8).eval()
    x = torch.randn(1, 3, height, width)
    times = []
    with torch.inference_mode():
        for _ in range(2):
            net(x)["out"].argmax(1)
        for _ in range(repeats):
            start = time.perf_counter()
            net(x)["out"].argmax(1)
            times.append((time.perf_counter() - start) * 1000)
    return statistics.median(times)


def ours_ms(agronav, threads, repeats):
    out = subprocess.run([agronav, "bench", "seg", "--no-training", "--threads", str(threads), "--repeats",
                          str(repeats), "--architecture", "mobilenetv3-large-lraspp"],
                         check=True, capture_output=True, text=True).stdout
    row = next(line for line in out.splitlines() if line.startswith("mobilenetv3-large-lraspp"))
    fields = row.split()
    return float(fields[2]), float(fields[3])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agronav", default="build/bin/agronav")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=10)
    args = parser.parse_args()
    ours_640, ours_1280 = ours_ms(args.agronav, args.threads, args.repeats)
    peer_640 = peer_ms(args.threads, args.repeats, 360, 640)
    peer_1280 = peer_ms(args.threads, args.repeats, 720, 1280)
    print(f"threads {args.threads}, median of {args.repeats} runs, batch 1")
    print(f"{'input':>10} {'agronav ms':>11} {'torchvision ms':>15} {'ours/peer':>10}")
    for name, ours, peer in (("640x360", ours_640, peer_640), ("1280x720", ours_1280, peer_1280)):
        print(f"{name:>10} {ours:11.2f} {peer:15.2f} {ours / peer:10.2f}")


if __name__ == "__main__":
    main()
