#!/usr/bin/env bash
# One-step set-up on a fresh Debian 12 machine:
#   scripts/setup.sh demo   install dependencies, build, run `agronav demo`
#   scripts/setup.sh test   install dependencies, build, run the test suite
#   scripts/setup.sh build  install dependencies and build only
# Every dependency is a Debian package; nothing is downloaded from elsewhere.
set -euo pipefail

mode=${1:-demo}
root=$(cd "$(dirname "$0")/.." && pwd)
build=${AGRONAV_BUILD_DIR:-$root/build}
jobs=${AGRONAV_JOBS:-$(nproc)}

packages=(build-essential cmake ninja-build ccache pkg-config
  libtorch-dev libdnnl-dev libopenblas0-openmp libopencv-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
  libyaml-cpp-dev libspdlog-dev libfmt-dev libeigen3-dev
  python3 python3-numpy python3-torch
  python3-torchvision)  # bench/peer_lraspp.py's torchvision peer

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
    install_packages
    build_project
    (cd "$build" && ctest -j "$jobs" --output-on-failure --timeout 900)
    ;;
  build)
    install_packages
    build_project
    ;;
  *)
    echo "usage: scripts/setup.sh demo|test|build" >&2
    exit 2
    ;;
esac
