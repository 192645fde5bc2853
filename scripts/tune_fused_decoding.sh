#!/usr/bin/env bash
# Chooses the fused model's decoding (the Hough threshold and the lane's
# min_relative_score) on data that is neither the CRDLD validation split nor
# the held-out evaluation fields: the CRDLD training split and synthetic
# fields of their own seeds (9201 ground, 9202 aerial). Prints one line per
# (threshold, min_relative_score): rows Avg. F on CRDLD train and the median
# lane-centre offset (of W) and lanes found on each set.
#   scripts/tune_fused_decoding.sh MODEL [build/bin/agronav]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
model=${1:?usage: tune_fused_decoding.sh MODEL [agronav]}
agronav=${2:-$root/build/bin/agronav}
data=$root/../shared/data
out=$root/eval/tune
threads=${AGRONAV_THREADS:-2}
mkdir -p "$out"
for preset in ground aerial; do
  seed=$([ "$preset" = ground ] && echo 9201 || echo 9202)
  [ -f "$out/synth-$preset/synth.json" ] ||
    "$agronav" synth --count 100 --out "$out/synth-$preset" --preset "$preset" --seed "$seed" --threads "$threads" >/dev/null
done
metric() {  # metrics.json key
  /usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, m))" "$1" "$2"
}
printf '%-9s %-9s %-12s %-26s %-26s %-26s\n' threshold relative crdld-F crdld-offset/lanes ground-offset/lanes aerial-offset/lanes
for threshold in ${THRESHOLDS:-0.1 0.15 0.2 0.3}; do
  for relative in ${RELATIVE:-0 0.25 0.5}; do
    dir=$out/t$threshold-r$relative
    mkdir -p "$dir"
    printf 'lane: {min_relative_score: %s}\n' "$relative" >"$dir/config.yaml"
    flags=(--method fused --model "$model" --line-threshold "$threshold" --config "$dir/config.yaml" --threads "$threads" --worst 0)
    "$agronav" eval lines --dataset "crdld:$data/crdld-train:train" "${flags[@]}" --output "$dir/crdld-lines" >/dev/null 2>&1
    row="$(printf '%-9s %-9s %-12s' "$threshold" "$relative" "$(metric "$dir/crdld-lines/metrics.json" 'round(mean_f, 4)')")"
    for set in "crdld:$data/crdld-train:train" "synth:$out/synth-ground" "synth:$out/synth-aerial"; do
      name=$(echo "$set" | cut -d: -f1)-$(basename "$(echo "$set" | cut -d: -f2)")
      "$agronav" eval centerline --dataset "$set" "${flags[@]}" --output "$dir/$name" >/dev/null 2>&1
      row+=" $(printf '%-26s' "$(metric "$dir/$name/metrics.json" '"%.4f/%d" % (abs_offset_error["median"], both)')")"
    done
    echo "$row"
  done
done
