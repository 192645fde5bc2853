#!/usr/bin/env bash
# Issue 38's first goal: a base trained without CRDLD (the default recipe on
# the textured synthetic fields, `--leave-out crdld`, 750 iterations), then
# `agronav adapt` on CRDLD's 375 training images with no labels (in name
# order: the first 225 adapt, the last 150 check), its replay without CRDLD.
# CRDLD val rows F, a guard in the card, is then the held-out score.
# Writes runs/adapt-loso-crdld/ (base/, train-images/, adapted/).
#   scripts/adapt_leave_crdld_out.sh [build/bin/agronav]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
agronav=${1:-$root/build/bin/agronav}
threads=${AGRONAV_THREADS:-2}
data=../shared/data
out=$root/runs/adapt-loso-crdld
cd "$root"
mkdir -p "$out"

[ -f data/synth-fused-textured/synth.json ] ||
  "$agronav" synth --count 3000 --out data/synth-fused-textured --preset mixed --seed 7 --threads "$threads" \
    --textures cwfid:$data/cwfid:train peanut:$data/peanut:train dpa-maize:$data/dpa-maize:train >/dev/null

# The base: the default recipe on the textured fields, without CRDLD.
sed 's#synth:data/synth-fused:#synth:data/synth-fused-textured:#' configs/train_fused_mobilenetv3_small.yaml > "$out/base.yaml"
if [ ! -f "$out/base/last.agronav" ]; then
  resume=()
  [ -f "$out/base/checkpoint.pt" ] && resume=(--resume)
  "$agronav" train fused --config "$out/base.yaml" --leave-out crdld --stop-after 750 -o "$out/base" \
    --threads "$threads" "${resume[@]}"
fi

# CRDLD's training images, as a folder in name order (the split's list from an evaluation of it).
if [ ! -d "$out/train-images" ]; then
  "$agronav" eval lines --dataset crdld:$data/crdld-train:train --model "$out/base/last.agronav" \
    --output "$out/train-list" --threads "$threads" >/dev/null
  mkdir -p "$out/train-images.partial"
  tail -n +2 "$out/train-list/per_image.csv" | cut -d, -f2 | while read -r image; do
    ln -s "$root/$image" "$out/train-images.partial/$(basename "$image")"
  done
  mv "$out/train-images.partial" "$out/train-images"
fi

resume=()
[ -f "$out/adapted/progress.json" ] && resume=(--resume)
start=$(date +%s)
"$agronav" adapt --input "$out/train-images" --output "$out/adapted" --model "$out/base/last.agronav" \
  --config configs/adapt_leave_crdld_out.yaml --leave-out crdld --threads "$threads" "${resume[@]}"
echo "adapt: $(( $(date +%s) - start )) s wall; the numbers: $out/adapted/model.md"
