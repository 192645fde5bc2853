#!/usr/bin/env bash
# Issue 18's closed-loop goals: `agronav sim` on several seeds (100 m of rows,
# two hazards each), one line per seed and the worst case over them.
#   [SEEDS="1 2 3 4 5"] [MODEL=M] scripts/simulate_navigation.sh [build/bin/agronav]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
agronav=${1:-$root/build/bin/agronav}
out=$root/eval/sim
threads=${AGRONAV_THREADS:-2}
model_flag=${MODEL:+--model $MODEL}
for seed in ${SEEDS:-1 2 3 4 5}; do
  "$agronav" sim --config "$root/configs/sim.yaml" --output "$out/seed-$seed" --seed "$seed" \
    --threads "$threads" $model_flag 2>/dev/null | sed -n 1p | sed "s|^|seed $seed: |"
done
/usr/bin/python3 - "$out" ${SEEDS:-1 2 3 4 5} <<'PY'
import json, sys
out, seeds = sys.argv[1], sys.argv[2:]
s = [json.load(open(f"{out}/seed-{k}/summary.json")) for k in seeds]
n = len(s)
print(f"{n} seeds: cross-track mean {100*sum(x['cross_track_m']['mean'] for x in s)/n:.2f} cm "
      f"(worst {100*max(x['cross_track_m']['mean'] for x in s):.2f}), p95 worst {100*max(x['cross_track_m']['p95'] for x in s):.2f} cm, "
      f"heading mean {sum(x['heading_deg']['mean'] for x in s)/n:.2f} deg (worst {max(x['heading_deg']['mean'] for x in s):.2f}); "
      f"departures {sum(x['departures'] for x in s)}, false stops {sum(x['false_stops'] for x in s)}; "
      f"hazards {sum(x['hazards']['stopped'] for x in s)} of {sum(x['hazards']['total'] for x in s)} stopped for, "
      f"max delay {max(x['hazards']['max_delay_s'] for x in s):.2f} s; {sum(x['distance_m'] for x in s):.0f} m driven")
PY
