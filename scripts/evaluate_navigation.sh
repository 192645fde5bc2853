#!/usr/bin/env bash
# The navigation goals of docs/results.md, measured for three methods on the
# same data: a fused model, the classical baseline, and the classical
# overlay with the shipped row-line model. Writes eval/<method>/<set>/ and
# prints one line per measurement.
#   [FUSED_MODEL=M] [FUSED_FLAGS=...] scripts/evaluate_navigation.sh [build/bin/agronav]
# (default: the shipped fused model with the pipeline's default decoding)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
agronav=${1:-$root/build/bin/agronav}
data=$root/../shared/data
out=$root/eval
threads=${AGRONAV_THREADS:-2}

# Held-out synthetic fields, seeds that no training set used.
declare -A held_out_seed=([ground]=9101 [aerial]=9102 [cab]=9104)
for preset in ground aerial cab; do
  seed=${held_out_seed[$preset]}
  [ -f "$out/synth-$preset/synth.json" ] ||
    "$agronav" synth --count 150 --out "$out/synth-$preset" --preset "$preset" --seed "$seed" --threads "$threads" >/dev/null
done

# Held-out fields of each kind (issue 37), ground cameras, and bare ridges from a cab.
kinds="ridges seedlings canopy mulch vineyard track"
for kind in $kinds; do
  [ -f "$out/synth-field-$kind/synth.json" ] ||
    "$agronav" synth --count 40 --out "$out/synth-field-$kind" --preset ground --field "$kind" --seed 9301 --threads "$threads" >/dev/null
done
[ -f "$out/synth-field-ridges-cab/synth.json" ] ||
  "$agronav" synth --count 40 --out "$out/synth-field-ridges-cab" --preset cab --field ridges --seed 9302 --threads "$threads" >/dev/null

fused_model=${FUSED_MODEL:-$root/models/nav-fused-mobilenetv3-small-os16-hough-context.agronav}
declare -A methods=(
  [fused]="--method fused --model $fused_model ${FUSED_FLAGS:-}"
  [classical]="--method classical"
  [classical-line-model]="--method classical --line-model $root/models/lines-crdld-rows-mobilenetv2.agronav"
)
for name in ${METHODS:-fused classical classical-line-model}; do
  if [ "$name" = fused ] && [ ! -f "$fused_model" ]; then
    echo "fused: no model at $fused_model (set FUSED_MODEL); skipped"
    continue
  fi
  flags=${methods[$name]}
  run() {  # kind set spec
    "$agronav" eval "$1" --dataset "$3" $flags --threads "$threads" --worst 4 --output "$out/$name/$2" 2>/dev/null |
      sed -n '2,3p' | sed "s|^|$name $1 $2: |"
  }
  run lines crdld-val "crdld:$data/crdld-train:val"
  run centerline crdld-val "crdld:$data/crdld-train:val"
  run centerline synth-ground "synth:$out/synth-ground"
  run centerline synth-aerial "synth:$out/synth-aerial"
  run centerline synth-cab "synth:$out/synth-cab"
  for kind in $kinds ridges-cab; do run centerline "synth-field-$kind" "synth:$out/synth-field-$kind"; done
  if [ "$name" != classical-line-model ]; then
    run seg cwfid-test "cwfid:$data/cwfid:test"
    run seg peanut-test "peanut:$data/peanut:test"
    run seg perspective-veg "perspective-veg:$data/perspective-veg"
    run seg dpa-maize-test "dpa-maize:$data/dpa-maize:test"
  fi
done
