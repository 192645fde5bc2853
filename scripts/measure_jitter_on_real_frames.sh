#!/usr/bin/env bash
# Issue 18's jitter goal on real field pixels, for want of a real video: each
# of CRDLD's validation frames (ids ending in 7) becomes a 60-frame clip of a
# camera that sways slowly sideways (a shear that moves the bottom row by up
# to SWAY_PX, default 6, and keeps the top, one period in 60 frames: the
# truth moves at most 0.6 px a frame; 0: a still camera) and, frame by frame, as a video camera's pixels change:
# sensor noise (sigma 3), a brightness flicker of 3%, a JPEG quality drawn in
# 70-95. `agronav run` reads each clip with --tracking on and off; the
# figure is the median over the clips of the median and p95 of
# |offset(t) - offset(t-1)| (fractions of the width), and the truth's own.
# Not a real video: real pixels, a simulated camera.
#   [CLIPS=12] [SWAY_PX=6] [FLAGS="--model M"] scripts/measure_jitter_on_real_frames.sh [build/bin/agronav]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
agronav=${1:-$root/build/bin/agronav}
out=$root/eval/jitter-real
rm -rf "$out"
mkdir -p "$out"
/usr/bin/python3 - "$root/../shared/data/crdld-train/image" "$out" "${CLIPS:-12}" "${SWAY_PX:-6}" <<'PY'
import math, os, sys
import torch
from torchvision.io import read_image, write_jpeg
src, out, clips, sway = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
ids = sorted(int(f[:-4]) for f in os.listdir(src) if f.endswith(".jpg") and f[:-4].isdigit() and int(f[:-4]) % 10 == 7)
g = torch.Generator().manual_seed(18)
for clip in ids[:clips]:
    image = read_image(f"{src}/{clip}.jpg").float()
    _, h, w = image.shape
    os.makedirs(f"{out}/clip-{clip}/frames")
    with open(f"{out}/clip-{clip}/truth.txt", "w") as truth:
        for t in range(60):
            shift = sway * math.sin(2 * math.pi * t / 60)  # px at the bottom row
            ys, xs = torch.meshgrid(torch.arange(h).float(), torch.arange(w).float(), indexing="ij")
            x_src = xs - shift * ys / (h - 1)
            grid = torch.stack([2 * (x_src + 0.5) / w - 1, 2 * (ys + 0.5) / h - 1], -1)[None]
            frame = torch.nn.functional.grid_sample(image[None], grid, mode="bilinear", padding_mode="border",
                                                    align_corners=False)[0]
            gain = 1 + 0.03 * (2 * torch.rand(1, generator=g).item() - 1)
            frame = frame * gain + 3 * torch.randn(frame.shape, generator=g)
            quality = int(torch.randint(70, 96, (1,), generator=g).item())
            write_jpeg(frame.clamp(0, 255).round().to(torch.uint8), f"{out}/clip-{clip}/frames/{t:03d}.jpg", quality)
            truth.write(f"{shift / w}\n")
PY
for clip in "$out"/clip-*; do
  for tracking in on off; do
    # shellcheck disable=SC2086  # FLAGS: several words
    "$agronav" run --input "$clip/frames" --output "$clip/$tracking" --tracking "$tracking" --no-annotated \
      --threads "${AGRONAV_THREADS:-2}" ${FLAGS:-} >/dev/null 2>&1
  done
done
/usr/bin/python3 - "$out" <<'PY'
import json, os, statistics, sys
out = sys.argv[1]

def steps(values):
    return [abs(b - a) for a, b in zip(values, values[1:]) if a is not None and b is not None]

def p95(v):
    v = sorted(v)
    return v[min(len(v) - 1, int(0.95 * len(v)))]

rows = {"on": [], "off": [], "truth": []}
for clip in sorted(os.listdir(out)):
    d = f"{out}/{clip}"
    for tracking in ("on", "off"):
        recs = [json.loads(l) for l in open(f"{d}/{tracking}/results.jsonl")]
        key = "tracking" if tracking == "on" else "steering"
        offsets = [(r[key] or {}).get("offset") for r in recs]
        s = steps(offsets)
        if len(s) >= 10:
            rows[tracking].append((statistics.median(s), p95(s)))
    s = steps([float(x) for x in open(f"{d}/truth.txt")])
    rows["truth"].append((statistics.median(s), p95(s)))
med = {k: (statistics.median(a for a, _ in v), statistics.median(b for _, b in v)) for k, v in rows.items()}
print(f"{len(rows['off'])} clips: jitter median {med['on'][0]:.4f} W tracked / {med['off'][0]:.4f} W per frame "
      f"(ratio {med['on'][0] / med['off'][0]:.2f}); p95 {med['on'][1]:.4f} / {med['off'][1]:.4f} "
      f"(ratio {med['on'][1] / med['off'][1]:.2f}); the truth's own {med['truth'][0]:.4f} / {med['truth'][1]:.4f}")
PY
