#!/bin/bash
# agronav run --method classical loads no libtorch, libc10, oneDNN or library
# of ours on them (the dynamic linker's own record, LD_DEBUG=files); the
# default run, the fused model, does: the check can fail. (libgomp is
# OpenCV's here: Debian's libopencv_core needs LAPACK, which is OpenBLAS's
# OpenMP build.) Usage: classical_run_without_torch_test.sh AGRONAV FRAMES_DIR SCRATCH
set -euo pipefail
agronav=$1 frames=$2 scratch=$3
rm -rf "$scratch" && mkdir -p "$scratch/in"
cp "$frames/0.jpg" "$frames/10.jpg" "$scratch/in/"

said() {  # what a run printed besides the linker's records
  grep -v 'file=\|^ *[0-9]*:' "$1" | tail -5
}

loaded() {  # the libraries one run loaded, by the linker's "file=" records, into a file
  grep -o 'file=[^ ]*' "$1" | sed 's/^file=//' | sort -u >"$2"
}

LD_DEBUG=files "$agronav" run --method classical --input "$scratch/in" --output "$scratch/classical" \
  --no-annotated 2>"$scratch/classical.log" >/dev/null || { said "$scratch/classical.log"; echo "classical run failed"; exit 1; }
test "$(grep -c '"method":"classical"' "$scratch/classical/results.jsonl")" -eq 2 || { echo "classical run: 2 classical records wanted"; exit 1; }
loaded "$scratch/classical.log" "$scratch/classical.loaded"
if grep -E 'lib(torch|c10|dnnl|agronav_models|agronav_nn|agronav_tools|agronav_cli_tools)' "$scratch/classical.loaded"; then
  echo "FAIL: the classical run loaded the libraries above"
  exit 1
fi

LD_DEBUG=files "$agronav" run --input "$scratch/in" --output "$scratch/fused" --no-annotated \
  2>"$scratch/fused.log" >/dev/null || { said "$scratch/fused.log"; echo "fused run failed"; exit 1; }
test "$(grep -c '"method":"fused"' "$scratch/fused/results.jsonl")" -eq 2 || { echo "fused run: 2 fused records wanted"; exit 1; }
loaded "$scratch/fused.log" "$scratch/fused.loaded"
grep 'libtorch_cpu' "$scratch/fused.loaded" >/dev/null || { echo "FAIL: the fused run shows no libtorch: the check cannot see it"; exit 1; }
echo "classical run: $(wc -l <"$scratch/classical.loaded") libraries, none of torch; fused run: libtorch loaded"
