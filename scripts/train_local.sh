#!/usr/bin/env bash
# Data-parallel training on this machine, for trying it out: N processes of
# `agronav train KIND --config CONFIG` form one group over the loopback
# (torchrun's variables: WORLD_SIZE, RANK, MASTER_ADDR=127.0.0.1,
# MASTER_PORT). Rank 0 prints to the terminal and writes the models; the
# others log to <output_dir>/rank-R.log. If one rank fails the others stop
# too, and the script exits with the first failure's status.
#   scripts/train_local.sh N CONFIG [seg|lines|fused] [more train flags]
# KIND defaults to fused; each process gets nproc/N threads (at least 1;
# --threads among the flags sets them); MASTER_PORT defaults to 29500.
# On several machines run the same command on each, without this script:
#   WORLD_SIZE=W RANK=R MASTER_ADDR=<rank 0's address> agronav train ...
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [ $# -lt 2 ]; then
  echo "usage: scripts/train_local.sh N CONFIG [seg|lines|fused] [train flags]" >&2
  exit 2
fi
world=$1 config=$2
kind=${3:-fused}
shift $(($# >= 3 ? 3 : 2))
agronav=${AGRONAV_BINARY:-$root/build/bin/agronav}
case "$world" in '' | *[!0-9]* | 0) echo "train_local: N must be a positive integer, not '$world'" >&2; exit 2 ;; esac
case "$kind" in seg | lines | fused) ;; *) echo "train_local: KIND must be seg, lines or fused, not '$kind'" >&2; exit 2 ;; esac
[ -f "$config" ] || { echo "train_local: $config: no such config" >&2; exit 2; }
threads=(--threads $(($(nproc) / world > 0 ? $(nproc) / world : 1)))
for flag in "$@"; do
  case "$flag" in --threads | --threads=*) threads=() ;; esac
done
logs=$(awk -F': *' '$1 == "output_dir" {print $2}' "$config")
logs=${logs:-.}
mkdir -p "$logs"
export WORLD_SIZE=$world MASTER_ADDR=127.0.0.1 MASTER_PORT=${MASTER_PORT:-29500}

pids=()
stop() { kill "${pids[@]}" 2>/dev/null || true; }
trap stop INT TERM
for ((r = 1; r < world; r++)); do
  RANK=$r "$agronav" train "$kind" --config "$config" "${threads[@]}" "$@" >"$logs/rank-$r.log" 2>&1 &
  pids+=($!)
done
RANK=0 "$agronav" train "$kind" --config "$config" "${threads[@]}" "$@" &
pids=($! "${pids[@]}")
status=0
for pid in "${pids[@]}"; do
  wait "$pid" || { [ "$status" -ne 0 ] || status=$?; stop; }
done
exit "$status"
