#!/usr/bin/env bash
# The navigation goals of docs/results.md, measured for three methods on the
# same data: the default (fused), the classical baseline, and the classical
# overlay with the shipped row-line model. Writes eval/<method>/<set>/ and
# prints one line per measurement.
#   scripts/evaluate_navigation.sh [build/bin/agronav]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
agronav=${1:-$root/build/bin/agronav}
data=$root/../shared/data
out=$root/eval
threads=${AGRONAV_THREADS:-2}

# Held-out synthetic fields, seeds that no training set used.
for preset in ground aerial; do
  seed=$([ "$preset" = ground ] && echo 9101 || echo 9102)
  [ -f "$out/synth-$preset/synth.json" ] ||
    "$agronav" synth --count 150 --out "$out/synth-$preset" --preset "$preset" --seed "$seed" --threads "$threads" >/dev/null
done

declare -A methods=(
  [fused]=""
  [classical]="--method classical"
  [classical-line-model]="--method classical --line-model $root/models/lines-crdld-rows-mobilenetv2.agronav"
)
for name in fused classical classical-line-model; do
  flags=${methods[$name]}
  run() {  # kind set spec
    "$agronav" eval "$1" --dataset "$3" $flags --threads "$threads" --worst 4 --output "$out/$name/$2" 2>/dev/null |
      sed -n '2,3p' | sed "s|^|$name $1 $2: |"
  }
  run lines crdld-val "crdld:$data/crdld-train:val"
  run centerline crdld-val "crdld:$data/crdld-train:val"
  run centerline synth-ground "synth:$out/synth-ground"
  run centerline synth-aerial "synth:$out/synth-aerial"
  if [ "$name" != classical-line-model ]; then
    run seg cwfid-test "cwfid:$data/cwfid:test"
    run seg peanut-test "peanut:$data/peanut:test"
    run seg perspective-veg "perspective-veg:$data/perspective-veg"
  fi
done
