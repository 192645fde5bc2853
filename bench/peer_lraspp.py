#!/usr/bin/env python3
"""Python peer for `agronav bench seg` and `agronav bench pipeline`: torchvision's
lraspp_mobilenet_v3_large with Debian's python3-torch, eager and in
channels_last, same input size and threads, and the ratio of agronav's time to it.

  /usr/bin/python3 bench/peer_lraspp.py --agronav build/bin/agronav --threads 2             # seg networks
  /usr/bin/python3 bench/peer_lraspp.py --pipeline --model M   # a whole fused frame (M: agronav train fused)
  AGRONAV_ISA=avx2 /usr/bin/python3 bench/peer_lraspp.py --pipeline --model M   # both on the AVX2 route

--pipeline compares agronav's whole fused frame (`bench pipeline --method
fused`: the network, lines, lane; decode excluded) with torchvision's segmentation
alone. Under AGRONAV_ISA the peer runs on the same route (ATEN_CPU_CAPABILITY,
ONEDNN_MAX_CPU_ISA); bf16 is timed only where the CPU has bfloat16 units.

It needs Debian's python3-torchvision besides python3-torch (scripts/setup.sh
installs both; by hand, `apt-get install python3-torchvision`).

The two networks are not the same: agronav follows the Agronav reference
(mmsegmentation's LR-ASPP, output stride 8, head at 1/2 resolution), torchvision's
works at stride 16 with a lighter head. Both have random weights (no
downloads); speed does not depend on the values. Both run in float32 and in
bfloat16, and with the same element-wise kernels: agronav opts into libtorch's
AVX-512 kernels on CPUs with bfloat16 units (agronav/cpu_isa.hpp), so this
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


ROUTE = os.environ.get("AGRONAV_ISA", "")
if ROUTE in ("avx2", "portable"):
    os.environ.setdefault("ATEN_CPU_CAPABILITY", "avx2" if ROUTE == "avx2" else "default")
    os.environ.setdefault("ONEDNN_MAX_CPU_ISA", "AVX2" if ROUTE == "avx2" else "SSE41")
elif "ATEN_CPU_CAPABILITY" not in os.environ and cpu_has_bfloat16():
    os.environ["ATEN_CPU_CAPABILITY"] = "avx512"
BFLOAT16 = cpu_has_bfloat16() and ROUTE in ("", "avx512")

import torch  # noqa: E402  (after the kernel choice above)

try:
    from torchvision.models.segmentation import lraspp_mobilenet_v3_large  # noqa: E402
except ImportError:
    raise SystemExit("peer_lraspp.py: torchvision is not installed (apt-get install python3-torchvision)")


def peer_ms(threads, repeats, height, width, dtype, channels_last=False):
    torch.set_num_threads(threads)
    net = lraspp_mobilenet_v3_large(weights=None, weights_backbone=None, num_classes=8).eval().to(dtype)
    x = torch.randn(1, 3, height, width).to(dtype)
    if channels_last:
        net = net.to(memory_format=torch.channels_last)
        x = x.contiguous(memory_format=torch.channels_last)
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


def pipeline_ms(agronav, threads, frames, model):
    """Median total ms of agronav's fused frame at 640x360 and 1280x720."""
    command = [agronav, "bench", "pipeline", "--method", "fused", "--threads", str(threads), "--frames", str(frames)]
    out = subprocess.run(command + (["--model", model] if model else []),
                         check=True, capture_output=True, text=True).stdout
    totals = {}
    for line in out.splitlines():
        fields = line.split()
        if fields and fields[0] in ("640x360", "1280x720"):
            totals[fields[0]] = float(fields[8])  # frame, frames, seg "(p90 x)", lines "(p90 x)", total ...
    return totals, out.splitlines()[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agronav", default="build/bin/agronav")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--pipeline", action="store_true", help="agronav's fused frame against the peer's segmentation")
    parser.add_argument("--model", default="", help="fused model for --pipeline (else agronav's default path)")
    args = parser.parse_args()
    kernels = os.environ.get("ATEN_CPU_CAPABILITY", "libtorch's default")
    print(f"threads {args.threads}, median of {args.repeats} runs, batch 1, element-wise kernels: {kernels}, "
          f"route {ROUTE or 'the CPU best'}")
    sizes = (("640x360", 360, 640), ("1280x720", 720, 1280))
    if args.pipeline:
        totals, isa = pipeline_ms(args.agronav, args.threads, max(args.repeats, 30), args.model)
        print(f"agronav: {isa}")
        print(f"{'input':>10} {'agronav frame ms':>17} {'peer eager ms':>14} {'peer NHWC ms':>13} {'ours/NHWC':>10}")
        for name, h, w in sizes:
            eager = peer_ms(args.threads, args.repeats, h, w, torch.float32)
            nhwc = peer_ms(args.threads, args.repeats, h, w, torch.float32, channels_last=True)
            print(f"{name:>10} {totals[name]:17.2f} {eager:14.2f} {nhwc:13.2f} {totals[name] / nhwc:10.2f}")
        return
    ours = ours_ms(args.agronav, args.threads, args.repeats)
    print(f"{'precision':>9} {'input':>10} {'agronav ms':>11} {'peer eager ms':>14} {'peer NHWC ms':>13} "
          f"{'ours/NHWC':>10}")
    for dtype, label in ((torch.float32, "fp32"), (torch.bfloat16, "bf16")):
        if dtype == torch.bfloat16 and not BFLOAT16:
            print("     bf16 skipped: no bfloat16 units on this route (emulated bf16 says nothing)")
            continue
        for (name, h, w), ms in zip(sizes, ours[dtype]):
            eager = peer_ms(args.threads, args.repeats, h, w, dtype)
            nhwc = peer_ms(args.threads, args.repeats, h, w, dtype, channels_last=True)
            print(f"{label:>9} {name:>10} {ms:11.2f} {eager:14.2f} {nhwc:13.2f} {ms / nhwc:10.2f}")


if __name__ == "__main__":
    main()
