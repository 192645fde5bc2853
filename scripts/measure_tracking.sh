#!/usr/bin/env bash
# Issue 18's tracking goals on synthetic drives with a known truth: the
# frame-to-frame jitter of the steering offset (median and p95 of
# |offset(t) - offset(t-1)|, fractions of the width) with tracking on and
# off (and the truth's own, which the drive's steering makes), and the
# tracked offset's lag behind the truth (the shift, in frames, that best
# aligns the two). `agronav synth --sequence` renders the drives.
#   [SEEDS="11 12 13"] [FLAGS="--model M"] scripts/measure_tracking.sh [build/bin/agronav]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
agronav=${1:-$root/build/bin/agronav}
out=$root/eval/tracking
threads=${AGRONAV_THREADS:-2}
for seed in ${SEEDS:-11 12 13}; do
  drive=$out/drive-$seed
  [ -f "$drive/synth.json" ] ||
    "$agronav" synth --sequence --count 200 --fps 10 --preset ground --seed "$seed" --out "$drive" --threads "$threads" >/dev/null
  for mode in on off; do
    "$agronav" run --input "$drive/sequence.mp4" --output "$drive/run-$mode" --tracking "$mode" --no-annotated \
      --threads "$threads" ${FLAGS:-} 2>/dev/null
  done
done
/usr/bin/python3 - "$out" ${SEEDS:-11 12 13} <<'PY'
import json, statistics, sys
out, seeds = sys.argv[1], sys.argv[2:]
def offsets(path, key):
    values = []
    for line in open(path):
        r = json.loads(line)
        t = r.get("tracking", {})
        values.append(t.get("offset") if key == "tracking" else (r["steering"] or {}).get("offset"))
    return values
def jitter(v):
    d = sorted(abs(b - a) for a, b in zip(v, v[1:]) if a is not None and b is not None)
    return statistics.median(d), d[min(len(d) - 1, int(0.95 * len(d)))]
for seed in seeds:
    d = f"{out}/drive-{seed}"
    truth = [json.load(open(f"{d}/truth/{i:06}.json")) for i in range(200)]
    true = [t["steering"]["offset"] if t["steering"] else None for t in truth]
    on, off = offsets(f"{d}/run-on/results.jsonl", "tracking"), offsets(f"{d}/run-off/results.jsonl", "frame")
    (m_on, p_on), (m_off, p_off), (m_true, p_true) = jitter(on), jitter(off), jitter(true)
    def error(shift):
        pairs = [(on[i], true[i - shift]) for i in range(max(0, shift), len(on)) if on[i] is not None and true[i - shift] is not None]
        return statistics.mean((a - b) ** 2 for a, b in pairs)
    lag = min(range(0, 6), key=error)
    print(f"seed {seed}: jitter median {m_on:.4f} W on / {m_off:.4f} W off (ratio {m_on / max(m_off, 1e-9):.2f}), "
          f"p95 {p_on:.4f} / {p_off:.4f} (ratio {p_on / max(p_off, 1e-9):.2f}); the truth's own {m_true:.4f} / {p_true:.4f}; "
          f"lag {lag} frames")
PY
