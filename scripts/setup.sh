#!/usr/bin/env bash
# One-step set-up on a fresh Debian 12 machine:
#   scripts/setup.sh demo   install dependencies, build, run `agronav demo`
#   scripts/setup.sh test   install dependencies, build, run the test suite
#   scripts/setup.sh build  install dependencies and build only
#   scripts/setup.sh deps   install dependencies only (and AGRONAV_EXTRA_PACKAGES)
#   scripts/setup.sh test-install   build, install into build/install, and
#                           build and run examples/ out of tree against it
#   scripts/setup.sh test-sanitize   the suite built with ASan + UBSan, then
#                           the concurrency tests with ThreadSanitizer
#   scripts/setup.sh test-arm64   cross-build for aarch64 against an arm64
#                           sysroot made apart (never :arm64 packages in the
#                           host) and run the unit tests under qemu
# Every dependency is a Debian package; nothing is downloaded from elsewhere.
set -euo pipefail

mode=${1:-demo}
root=$(cd "$(dirname "$0")/.." && pwd)
build=${AGRONAV_BUILD_DIR:-$root/build}
jobs=${AGRONAV_JOBS:-$(nproc)}

packages=(build-essential cmake ninja-build ccache pkg-config
  libtorch-dev libdnnl-dev libopenblas0-openmp libopencv-dev libgloo-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
  libyaml-cpp-dev libspdlog-dev libfmt-dev libeigen3-dev
  python3 python3-numpy python3-torch
  python3-torchvision  # bench/peer_lraspp.py's torchvision peer
  ros-core libroscpp-dev libsensor-msgs-dev libgeometry-msgs-dev libstd-msgs-dev libcv-bridge-dev)  # agronav_ros

install_packages() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
}

# aarch64: host tools, and the target's libraries in a sysroot of their own.
arm64_tools=(build-essential cmake ninja-build ccache pkg-config g++-aarch64-linux-gnu qemu-user-static mmdebstrap)
arm64_libraries=libtorch-dev,libdnnl-dev,libopenblas0-openmp,libopencv-dev,libgloo-dev,libgtest-dev,libgmock-dev,libcli11-dev
arm64_libraries+=,nlohmann-json3-dev,libyaml-cpp-dev,libspdlog-dev,libfmt-dev,libeigen3-dev,libstdc++-12-dev
# Under qemu (about 10x slower than native; each binary once, since loading
# libtorch alone takes seconds), as a Cortex-A76 (Raspberry Pi 5; NEON, no
# SVE; AGRONAV_QEMU_CPU sets another): the core and network-runtime suites
# (scope nn: geometry, classical rows, lanes; layers, convolutions, every
# kernel), then (scope all) the runtime suite and the whole of agronav_tests
# (models, pipeline, training, evaluation, synthesis), in $jobs gtest shards
# at once; AGRONAV_ARM64_TESTS narrows it to a gtest filter. Tests that
# start the program start it under the toolchain's qemu. The CLI's
# end-to-end suite (five minutes natively, hours under qemu) is not part of it.

make_arm64_sysroot() {
  local sysroot=$1
  # A sysroot made for another package list is made again.
  [ "$(cat "$sysroot/.agronav-complete" 2>/dev/null)" = "$arm64_libraries" ] && return 0
  rm -rf "$sysroot"
  mkdir -p "$(dirname "$sysroot")"  # mmdebstrap needs the target's parent (a clean clone has no build-arm64/)
  if ! mmdebstrap --variant=extract --arch=arm64 --include="$arm64_libraries" bookworm "$sysroot"; then
    echo "setup: cannot make the arm64 sysroot (mmdebstrap needs a Debian mirror)" >&2
    return 3
  fi
  # The extract variant runs no maintainer scripts: the BLAS and LAPACK
  # alternatives that libtorch links against are set by hand.
  local lib=$sysroot/usr/lib/aarch64-linux-gnu
  for so in libblas.so.3 liblapack.so.3 libopenblas.so.0; do ln -sf "openblas-openmp/$so" "$lib/$so"; done
  echo "$arm64_libraries" >"$sysroot/.agronav-complete"
}

# AGRONAV_ARM64_SCOPE=nn: only agronav_core and agronav_nn and their tests
# (what CI runs: about 10 minutes); all (the default): the pipeline, the
# models (opened on demand, as on x86) and the CLI as well.
test_arm64() {
  packages=("${arm64_tools[@]}")
  install_packages
  local build_arm64=${AGRONAV_ARM64_BUILD_DIR:-$root/build-arm64} scope=${AGRONAV_ARM64_SCOPE:-all}
  export AGRONAV_ARM64_SYSROOT=${AGRONAV_ARM64_SYSROOT:-$build_arm64/sysroot}
  make_arm64_sysroot "$AGRONAV_ARM64_SYSROOT" || exit $?
  cmake -S "$root" -B "$build_arm64" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_TOOLCHAIN_FILE="$root/cmake/aarch64-linux-gnu.cmake" -DAGRONAV_BUILD_BENCHMARKS=OFF
  local targets=(agronav_core_tests agronav_nn_tests)
  [ "$scope" = all ] && targets+=(agronav_runtime_tests agronav_tests agronav_cli)
  cmake --build "$build_arm64" -j "$jobs" --target "${targets[@]}"
  local qemu=(qemu-aarch64-static -cpu "${AGRONAV_QEMU_CPU:-cortex-a76}" -L "$AGRONAV_ARM64_SYSROOT")
  "${qemu[@]}" "$build_arm64/tests/agronav_core_tests"
  "${qemu[@]}" "$build_arm64/tests/agronav_nn_tests"
  [ "$scope" = all ] || return 0
  "${qemu[@]}" "$build_arm64/tests/agronav_runtime_tests"  # the learned models opened on demand
  run_gtest_shards "$build_arm64/agronav_tests-shard" "${qemu[@]}" "$build_arm64/tests/agronav_tests" \
    --gtest_filter="${AGRONAV_ARM64_TESTS:-*}"
}

# run_gtest_shards LOG COMMAND...: $jobs processes of COMMAND, each one
# gtest shard, logs in LOG.N; the summary of each, and a failure if any fails.
run_gtest_shards() {
  local log=$1 shard status=0
  shift
  local pids=()
  for ((shard = 0; shard < jobs; shard++)); do
    GTEST_TOTAL_SHARDS=$jobs GTEST_SHARD_INDEX=$shard "$@" >"$log.$shard" 2>&1 &
    pids+=($!)
  done
  for ((shard = 0; shard < jobs; shard++)); do
    wait "${pids[$shard]}" || status=1
    echo "shard $shard of $jobs ($log.$shard):"
    grep -E '^\[  (PASSED|SKIPPED|FAILED) ' "$log.$shard" || tail -20 "$log.$shard"
  done
  return "$status"
}

# The installed package as a user meets it: cmake --install, then the
# examples built out of tree (find_package and pkg-config) and run on real
# field frames; the classical example must load no torch.
test_install() {
  local prefix=$build/install frames=$build/install-frames
  rm -rf "$prefix" "$frames"
  cmake --install "$build" --prefix "$prefix"
  mkdir -p "$frames"
  for i in 0 2 5 7 10; do cp "$root/../shared/data/crdld-train/image/$i.jpg" "$frames/"; done
  cmake -S "$root/examples/minimal" -B "$build/examples/minimal" -G Ninja -DCMAKE_PREFIX_PATH="$prefix"
  cmake --build "$build/examples/minimal"
  AGRONAV_MODEL="$prefix/share/agronav/models/nav-fused-mobilenetv3-small-os16-hough-context.agronav" \
    "$build/examples/minimal/agronav_minimal" "$frames" | tee "$build/examples/minimal.out"
  [ "$(grep -c offset "$build/examples/minimal.out")" -ge 3 ] || { echo "setup: the minimal example steered on fewer than 3 of 5 frames" >&2; return 1; }
  local classical=$build/examples/agronav_classical
  # (ldd lists what the libraries load too: OpenCV brings libgomp, never torch.)
  # shellcheck disable=SC2046  # pkg-config prints several words
  g++ -O2 "$root/examples/classical/main.cpp" $(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs agronav-core) \
    -Wl,-rpath,"$prefix/lib" -o "$classical"
  if ldd "$classical" | grep -E 'lib(torch|c10|dnnl)'; then echo "setup: the classical example loads torch" >&2; return 1; fi
  "$classical" "$frames"
  # The installed program: run on agronav alone, the fused default loading
  # agronav_models beside it, and a tools command from its module.
  local out=$build/examples/installed-run
  "$prefix/bin/agronav" run --method classical --input "$frames" --output "$out/classical" --no-annotated
  "$prefix/bin/agronav" run --input "$frames" --output "$out/fused" --no-annotated
  [ "$(grep -c '"method":"fused"' "$out/fused/results.jsonl")" -eq 5 ] || { echo "setup: the installed fused run gave fewer than 5 records" >&2; return 1; }
  "$prefix/bin/agronav" synth --count 1 --out "$out/synth" --seed 1 >/dev/null
}

# The whole suite under AddressSanitizer and UndefinedBehaviorSanitizer
# (any report fails the test that made it), then the tests of what may run
# at once (pipeline.hpp) under ThreadSanitizer. Debian's libtorch, OpenCV and
# OpenMP are not instrumented: what they allocate and free is checked, not
# their own accesses; under TSan their thread pools run one thread each
# (TSan cannot see the pools' synchronisation and would report it), so that
# the threads the tests start are the only ones. Suppressions: scripts/sanitizers/.
test_sanitize() {
  local asan=${AGRONAV_SANITIZE_BUILD_DIR:-$root/build-sanitize} tsan=${AGRONAV_TSAN_BUILD_DIR:-$root/build-tsan}
  local supp=$root/scripts/sanitizers
  cmake -S "$root" -B "$asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1" \
    -DAGRONAV_SANITIZE=ON -DAGRONAV_BUILD_BENCHMARKS=OFF
  cmake --build "$asan" -j "$jobs"
  # OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0: OpenCV's gPhoto2 backend, probed for a
  # camera index, runs libgphoto2's camera autodetection, which leaks its USB
  # device list (2,500 blocks a probe); the camera tests need V4L2 only.
  (cd "$asan" && OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0 \
    ASAN_OPTIONS=detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1 \
    LSAN_OPTIONS=suppressions=$supp/lsan.supp:print_suppressions=0 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ctest -j "$jobs" --output-on-failure --timeout 2400)
  cmake -S "$root" -B "$tsan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1" \
    -DAGRONAV_SANITIZE_THREADS=ON -DAGRONAV_BUILD_BENCHMARKS=OFF
  cmake --build "$tsan" -j "$jobs" --target agronav_tests
  TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp" OMP_NUM_THREADS=1 \
    OPENCV_FOR_THREADS_NUM=1 "$tsan/tests/agronav_tests" --gtest_filter='PipelineThreads.*'
}

build_project() {
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build "$build" -j "$jobs"
}

case "$mode" in
  demo)
    install_packages
    build_project
    "$build/bin/agronav" demo --output "$root/agronav-demo"
    ;;
  test)
    packages+=(chromium)  # the reports' check in a real browser
    install_packages
    build_project
    (cd "$build" && ctest -j "$jobs" --output-on-failure --timeout 900)
    test_install
    ;;
  test-install)
    install_packages
    build_project
    test_install
    ;;
  build)
    install_packages
    build_project
    ;;
  deps)
    # shellcheck disable=SC2206  # a list of package names
    packages+=(${AGRONAV_EXTRA_PACKAGES:-})
    install_packages
    ;;
  test-arm64)
    test_arm64
    ;;
  test-sanitize)
    install_packages
    test_sanitize
    ;;
  *)
    echo "usage: scripts/setup.sh demo|test|build|deps|test-install|test-sanitize|test-arm64" >&2
    exit 2
    ;;
esac
