#!/usr/bin/env bash
# Issue 20's soak: one long `agronav run` of the default model over real
# field frames (CRDLD's images, read again and again with --repeat, tracked as
# one sequence), stopped with SIGINT after MINUTES. Its resident memory is
# sampled every 5 s into DIR/rss.csv. Fails when, after the warm-up (the
# first tenth of the run, at least a minute), the memory grows by 5% or more
# of what it was then, or when a frame read has no record (file mode loses
# none: the records are numbered 0, 1, 2, ... without a gap).
#   scripts/soak.sh [MINUTES] [build/bin/agronav]     (AGRONAV_SOAK_DIR: eval/soak)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
minutes=${1:-30}
agronav=${2:-$root/build/bin/agronav}
out=${AGRONAV_SOAK_DIR:-$root/eval/soak}
frames=$root/../shared/data/crdld-train/image
rm -rf "$out"
mkdir -p "$out"

"$agronav" run --input "$frames" --output "$out/run" --tracking on --repeat 1000000 --no-annotated \
  --threads "${AGRONAV_THREADS:-2}" >"$out/run.log" 2>&1 &
pid=$!
start=$(date +%s)
echo "seconds,rss_kb" >"$out/rss.csv"
while kill -0 "$pid" 2>/dev/null; do
  now=$(($(date +%s) - start))
  rss=$(awk '/^VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  [ -n "$rss" ] && echo "$now,$rss" >>"$out/rss.csv"
  if [ "$now" -ge $((minutes * 60)) ]; then kill -INT "$pid"; break; fi
  sleep 5
done
status=0
wait "$pid" || status=$?
[ "$status" -eq 0 ] || { echo "soak: agronav run exited with $status (log: $out/run.log)" >&2; tail -5 "$out/run.log" >&2; exit 1; }

/usr/bin/python3 - "$out" <<'PY'
import csv, json, sys
out = sys.argv[1]
rows = [(int(r["seconds"]), int(r["rss_kb"])) for r in csv.DictReader(open(f"{out}/rss.csv"))]
summary = json.load(open(f"{out}/run/summary.json"))
frames = [json.loads(line)["frame"] for line in open(f"{out}/run/results.jsonl")]
duration = rows[-1][0]
warm = max(60, duration // 10)
base = [kb for s, kb in rows if s <= warm][-1]
later = [kb for s, kb in rows if s > warm]
peak = max(later) if later else base
growth = 100.0 * (peak - base) / base
lost = summary["frames"] - len(frames)
gaps = sum(1 for a, b in zip(frames, frames[1:]) if b != a + 1)
print(f"soak: {duration} s, {summary['frames']} frames ({summary['frames'] / max(duration, 1):.1f} a second), "
      f"{summary['ok']} with a lane, median {summary['median_timing_ms']['total']:.1f} ms a frame; "
      f"resident memory {base / 1024:.1f} MB after the {warm} s warm-up, at most {peak / 1024:.1f} MB after "
      f"({growth:+.2f}%), {rows[-1][1] / 1024:.1f} MB at the end; records {len(frames)}, lost {lost}, gaps {gaps}")
sys.exit(0 if growth < 5 and lost == 0 and gaps == 0 and frames and frames[0] == 0 else 1)
PY
