#!/usr/bin/env bash
# libFuzzer over every parser of outside data (issue 20), under ASan and UBSan:
#   scripts/fuzz.sh all [SECONDS]    each harness for SECONDS (default 60)
#   scripts/fuzz.sh NAME [SECONDS]   one of: run_config train_config model_file
#                                    line_files cvat_labelmap label_masks jsonl image video
# Builds build-fuzz/ with clang-14 (the whole project with fuzzer coverage),
# seeds build-fuzz/corpus/NAME from the project's configs, models, data and
# fuzz/seeds/, and runs each harness: a crash, an exception other than
# agronav's typed errors, a leak, undefined behaviour, an allocation over
# 4 GB or an input that takes over 10 s stops it with the input in
# build-fuzz/findings/, and the script exits non-zero. Corpora grow between
# runs. AGRONAV_FUZZ_BUILD_DIR moves the build; AGRONAV_FUZZ_SEED fixes
# libFuzzer's seed and AGRONAV_FUZZ_RUNS caps the executions, so that a run
# from the seeds alone repeats input for input (CI: seed 1, 20 s each, run
# clean here from the seeds alone before it went into CI).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${AGRONAV_FUZZ_BUILD_DIR:-$root/build-fuzz}
which=${1:-all} seconds=${2:-60}
all=(run_config train_config model_file line_files cvat_labelmap label_masks jsonl image video)
if [ "$which" = all ]; then targets=("${all[@]}"); else targets=("$which"); fi
for t in "${targets[@]}"; do
  [[ " ${all[*]} " == *" $t "* ]] || { echo "fuzz: no harness '$t' (${all[*]})" >&2; exit 2; }
done

AGRONAV_EXTRA_PACKAGES="clang-14 libfuzzer-14-dev libomp-14-dev" "$root/scripts/setup.sh" deps
CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DAGRONAV_FUZZ=ON -DAGRONAV_SANITIZE=ON \
  -DAGRONAV_BUILD_TESTS=OFF -DAGRONAV_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" --target "${targets[@]/#/fuzz_}"

data=$root/../shared/data
# seed NAME SELECTOR FILE...: FILE's bytes after the harness's selector byte
# (empty: none), at most 64 KiB of each.
seed() {
  local name=$1 selector=$2 dir=$build/corpus/$1
  shift 2
  mkdir -p "$dir"
  for f in "$@"; do
    [ -f "$f" ] || continue
    { [ -n "$selector" ] && printf "\\x$selector"; head -c 65536 "$f"; } >"$dir/seed-$selector-$(basename "$f")"
  done
}
first() { find "$@" -type f 2>/dev/null | sort | head -3; }
for t in "${targets[@]}"; do
  case $t in
    run_config) seed $t 00 "$root/configs/sim.yaml"; seed $t 01 "$root/configs/run.yaml" ;;
    train_config) seed $t 00 "$root"/configs/train_fused*.yaml; seed $t 01 "$root"/configs/train_seg*.yaml
                  seed $t 02 "$root"/configs/train_lines*.yaml ;;
    model_file) seed $t 00 "$root"/models/nav-fused-*.agronav; seed $t 01 "$root"/models/seg-*.agronav
                seed $t 02 "$root"/models/lines-*.agronav ;;
    line_files) seed $t 00281e $(first "$data/sel-train/lines"); seed $t 01281e "$root/fuzz/seeds/lines.nkl" ;;
    cvat_labelmap) printf 'background:0,0,0::\ncrop:0,255,0::\nweed:250,50,83::\n' >"$build/labelmap.txt"
                   seed $t "" "$build/labelmap.txt" ;;
    label_masks) seed $t 01 $(first "$data/cwfid/annotations"); seed $t 02 $(first "$data/peanut/labels")
                 seed $t 03 $(first "$data/perspective-veg" -name '*.png'); seed $t 05 $(first "$data/crdld-train/label") ;;
    jsonl) seed $t "" "$root/fuzz/seeds/results.jsonl" ;;
    image) seed $t "" $(first "$data/crdld-train/image") $(first "$data/cwfid/annotations") ;;
    video) seed $t "" "$root/fuzz/seeds/tiny.avi" ;;
  esac
done

mkdir -p "$build/findings"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
seed_flag=()
[ -n "${AGRONAV_FUZZ_SEED:-}" ] && seed_flag=(-seed="$AGRONAV_FUZZ_SEED")
[ -n "${AGRONAV_FUZZ_RUNS:-}" ] && seed_flag+=(-runs="$AGRONAV_FUZZ_RUNS")
failed=()
for t in "${targets[@]}"; do
  echo "fuzz: $t for ${seconds}s"
  if ! "$build/fuzz/fuzz_$t" "$build/corpus/$t" "${seed_flag[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
      -max_len=70000 -artifact_prefix="$build/findings/$t-" -print_final_stats=1 >"$build/findings/$t.log" 2>&1; then
    failed+=("$t")
    tail -40 "$build/findings/$t.log"
  fi
  grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" "$build/findings/$t.log" | tr '\n' ' '; echo
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in ${failed[*]} (inputs in $build/findings/)" >&2
  exit 1
fi
echo "fuzz: ${targets[*]}: no findings"
