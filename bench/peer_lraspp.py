#!/usr/bin/env python3
"""Python peer for `agronav bench seg`: torchvision's lraspp_mobilenet_v3_large
in eager mode with Debian's python3-torch, same input size and threads, and
the ratio of agronav's MobileNetV3-Large LR-ASPP time to it.

  /usr/bin/python3 bench/peer_lraspp.py --agronav build/bin/agronav --threads 2

It needs Debian's python3-torchvision besides python3-torch (scripts/setup.sh
installs both; by hand, `apt-get install python3-torchvision`).

The two networks are not the same: agronav follows the Agronav reference
(mmsegmentation's LR-ASPP, output stride 8, head at 1/2 resolution), torchvision's
works at stride 16 with a lighter head. Both have random weights (no
downloads); speed does not depend on the values. Both run in float32 and in
bfloat16, and with the same element-wise kernels: agronav opts into libtorch's
AVX-512 kernels on CPUs with bfloat16 units (agronav/precision.hpp), so this
script does the same before importing torch.
"""
import argparse
import os
import statistics
import subprocess
import time


def cpu_has_bfloat16():
    with open("/proc/cpuinfo") as f:
        flags = next((line for line in f if line.startswith("flags")), "").split()
    return "avx512_bf16" in flags or "amx_bf16" in flags


if "ATEN_CPU_CAPABILITY" not in os.environ and cpu_has_bfloat16():
    os.environ["ATEN_CPU_CAPABILITY"] = "avx512"

import torch  # noqa: E402  (after the kernel choice above)

try:
    from torchvision.models.segmentation import lraspp_mobilenet_v3_large  # noqa: E402
except ImportError:
    raise SystemExit("peer_lraspp.py: torchvision is not installed (apt-get install python3-torchvision)")


def peer_ms(threads, repeats, height, width, dtype):
    torch.set_num_threads(threads)
    net = lraspp_mobilenet_v3_large(weights=None, weights_backbone=None, num_classes=8).eval().to(dtype)
    x = torch.randn(1, 3, height, width).to(dtype)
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
    # name, params, fp32 640x360, fp32 1280x720, bf16 640x360, bf16 1280x720, ...
    return {torch.float32: (float(fields[2]), float(fields[3])), torch.bfloat16: (float(fields[4]), float(fields[5]))}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agronav", default="build/bin/agronav")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=10)
    args = parser.parse_args()
    ours = ours_ms(args.agronav, args.threads, args.repeats)
    kernels = os.environ.get("ATEN_CPU_CAPABILITY", "libtorch's default")
    print(f"threads {args.threads}, median of {args.repeats} runs, batch 1, element-wise kernels: {kernels}")
    print(f"{'precision':>9} {'input':>10} {'agronav ms':>11} {'torchvision ms':>15} {'ours/peer':>10}")
    for dtype, label in ((torch.float32, "fp32"), (torch.bfloat16, "bf16")):
        for (name, h, w), ms in zip((("640x360", 360, 640), ("1280x720", 720, 1280)), ours[dtype]):
            peer = peer_ms(args.threads, args.repeats, h, w, dtype)
            print(f"{label:>9} {name:>10} {ms:11.2f} {peer:15.2f} {ms / peer:10.2f}")


if __name__ == "__main__":
    main()
