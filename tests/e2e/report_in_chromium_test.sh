#!/usr/bin/env bash
# The report.html of `agronav run` on a video and of every `agronav eval`,
# loaded in headless Chromium (issue 19): no console message, every picture
# and chart shown, at least three figures for the video run. A damaged copy
# must fail the same check, so the check can fail.
#   report_in_chromium_test.sh AGRONAV CHECKER
set -euo pipefail
agronav=$1 checker=$2
command -v chromium >/dev/null || { echo "SKIP: no chromium (apt install chromium)"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$agronav" synth --count 30 --out seq --preset ground --size 320x180 --sequence --seed 5 >/dev/null
"$agronav" run --input seq/sequence.mp4 --output run --threads 2 >/dev/null 2>&1
python3 "$checker" run/report.html --min-figures 3
"$agronav" synth --count 6 --out set --preset ground --size 320x180 --seed 9 >/dev/null
"$agronav" eval lines --dataset synth-rows:set --output lines --worst 2 --threads 2 >/dev/null 2>&1
"$agronav" eval centerline --dataset synth:set --output centerline --worst 2 --threads 2 >/dev/null 2>&1
"$agronav" eval seg --dataset agroscapes:set --space adaptation --output seg --worst 2 --threads 2 >/dev/null 2>&1
for kind in lines centerline seg; do python3 "$checker" $kind/report.html --min-figures 3; done

sed 's|data:image/jpeg;base64,/9j/|data:image/jpeg;base64,AAAA|' run/report.html >damaged.html
if python3 "$checker" damaged.html --min-figures 3 >damaged.log; then
  echo "a report with a damaged picture passed the check:"; cat damaged.log; exit 1
fi
echo "the damaged copy failed the check, as it should"
