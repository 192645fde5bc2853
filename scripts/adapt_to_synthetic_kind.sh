#!/usr/bin/env bash
# Issue 38's synthetic held-out domain: a kind of field the base model never
# trained on (the default never saw canopy, mulch, vineyard or track), a
# 200-frame 640x360 drive through it (seed 9401), `agronav adapt` on it with
# the shipped config, then the lane centre of the base and of the adapted
# model (the model kept, else the stage's own) on the held-out set of that
# kind (40 images, seed 9301, as scripts/evaluate_navigation.sh makes it),
# scored against the exact truth. Writes eval/adapt-<kind>/.
#   scripts/adapt_to_synthetic_kind.sh KIND [build/bin/agronav]    (KIND: canopy, mulch, vineyard, track, ...)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
kind=${1:?a kind of field: canopy, mulch, vineyard, track, ridges, seedlings}
agronav=${2:-$root/build/bin/agronav}
threads=${AGRONAV_THREADS:-2}
base=${BASE_MODEL:-$root/models/nav-fused-mobilenetv3-small-os16-hough-context.agronav}
out=$root/eval/adapt-$kind
held_out=$root/eval/synth-field-$kind
mkdir -p "$out"
cd "$root"  # the adaptation config names its replay data from here

[ -f "$out/drive/synth.json" ] ||
  "$agronav" synth --count 200 --sequence --field "$kind" --preset ground --seed 9401 --out "$out/drive" --threads "$threads" >/dev/null
[ -f "$held_out/synth.json" ] ||
  "$agronav" synth --count 40 --field "$kind" --preset ground --seed 9301 --out "$held_out" --threads "$threads" >/dev/null

resume=()
[ -f "$out/adapted/progress.json" ] && resume=(--resume)
start=$(date +%s)
"$agronav" adapt --input "$out/drive/sequence.mp4" --output "$out/adapted" --model "$base" --threads "$threads" "${resume[@]}"
echo "adapt: $(( $(date +%s) - start )) s wall"

adapted=$out/adapted/model.agronav
if [ ! -f "$adapted" ]; then
  rounds=("$out"/adapted/round-*/checkpoints/last.agronav)
  adapted=${rounds[-1]}
  echo "not kept; scoring the last stage's own model: $adapted"
fi
for name in base adapted; do
  model=$base
  [ "$name" = adapted ] && model=$adapted
  "$agronav" eval centerline --dataset "synth:$held_out" --model "$model" --output "$out/eval-$name" \
    --threads "$threads" | sed "s/^/$name: /"
done
