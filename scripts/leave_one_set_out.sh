#!/usr/bin/env bash
# Leave one set out: the default model's recipe (configs/
# train_fused_mobilenetv3_small.yaml) trained once on every source and once
# without each of them, each run validated on every set. A set's score when
# it was held out, beside its score when it was trained on, says how far the
# recipe carries to a field it never saw. perspective-veg is held out of
# every run. The budget is short (ITERATIONS, BATCH, SIZE), so the scores
# rank recipes; they are not the shipped model's.
#   scripts/leave_one_set_out.sh [build/bin/agronav]     (synth data as in the recipe)
# Writes runs/loso/<held-out>/ and runs/loso/summary.md.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
agronav=${1:-$root/build/bin/agronav}
iterations=${ITERATIONS:-800}
batch=${BATCH:-4}
size=${SIZE:-256}
out=${OUT:-$root/runs/loso}
data=../shared/data
cd "$root"
declare -A source=(
  [crdld]="{dataset: \"crdld:$data/crdld-train:train\", weight: 2.0, pseudo_labels: excess-green}"
  [synth]="{dataset: \"synth:data/synth-fused:train\", weight: 1.0}"
  [cwfid]="{dataset: \"cwfid:$data/cwfid:train\", weight: 0.25}"
  [peanut]="{dataset: \"peanut:$data/peanut:train\", weight: 0.25}")
declare -A validation=(
  [crdld]="crdld:$data/crdld-train:val" [synth]="synth:data/synth-fused:val"
  [cwfid]="cwfid:$data/cwfid:test" [peanut]="peanut:$data/peanut:test" [perspective-veg]="perspective-veg:$data/perspective-veg")
sets=(crdld synth cwfid peanut)
[ -f data/synth-fused/synth.json ] ||
  "$agronav" synth --count 3000 --out data/synth-fused --preset mixed --seed 7 >/dev/null

for held in none "${sets[@]}"; do
  dir=$out/$held
  mkdir -p "$dir"
  {
    echo "architecture: fused-mobilenetv3-small"
    echo "input_size: [$size, $size]"
    echo "sources:"
    for s in "${sets[@]}"; do [ "$s" = "$held" ] || echo "  - ${source[$s]}"; done
    echo "validation:"
    echo "  lines: [\"${validation[crdld]}\", \"${validation[synth]}\"]"
    echo "  seg: [\"${validation[cwfid]}\", \"${validation[peanut]}\", \"${validation[perspective-veg]}\"]"
    echo "iterations: $iterations"
    echo "batch_size: $batch"
    echo "optimizer: {lr: 0.001, weight_decay: 0.0001, warmup: $((iterations / 16)), poly_power: 0.9, min_lr: 0.00001}"
    echo "line_loss_weight: 10"
    echo "weight_average: 0.99"
    echo "validate_every: $iterations"
    echo "checkpoint_every: 100"
    echo "seed: 2026"
    echo "output_dir: $dir"
  } >"$dir/config.yaml"
  resume=()
  [ -f "$dir/checkpoint.pt" ] && resume=(--resume)
  [ -f "$dir/last.agronav" ] || "$agronav" train fused --config "$dir/config.yaml" "${resume[@]}" >"$dir/train.log" 2>&1
done

# The table: one row per set, its score in each run (last validation).
score() {  # run set-name
  awk -F, -v set="$2" 'NR > 1 && index($2, set ":") == 1 { s = $3 } END { print s }' "$out/$1/validation.csv"
}
{
  echo "Leave one set out: $iterations iterations, batch $batch, ${size}x$size (scripts/leave_one_set_out.sh)."
  echo "Scores: rows Avg. F (crdld, synth), vegetation IoU (cwfid, peanut, perspective-veg)."
  echo
  echo "| set | trained on all | held out | with each other set held out |"
  echo "| --- | --- | --- | --- |"
  for s in "${sets[@]}" perspective-veg; do
    others=""
    for h in "${sets[@]}"; do [ "$h" = "$s" ] || others+="$h: $(score "$h" "$s"); "; done
    held=$([ "$s" = perspective-veg ] && echo "(always)" || score "$s" "$s")
    echo "| $s | $(score none "$s") | $held | ${others%; } |"
  done
} | tee "$out/summary.md"
