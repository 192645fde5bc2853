#!/usr/bin/env bash
# Which loops of each kernel GCC vectorises for aarch64 (NEON: 16-byte
# vectors): compiles each src/nn/kernels/*.cpp again with the cross build's
# own flags and -fopt-info-vec-optimized, and counts the vectorised loops.
# The kernels' portable loops are the aarch64 route (docs/architecture.md).
#   scripts/setup.sh test-arm64   # first: the cross build (build-arm64/)
#   scripts/arm64_vectorization.sh [build-arm64]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-arm64}
[ -f "$build/compile_commands.json" ] || { echo "no $build/compile_commands.json: run scripts/setup.sh test-arm64 first" >&2; exit 2; }
/usr/bin/python3 - "$build/compile_commands.json" <<'PY'
import json, re, shlex, subprocess, sys
for entry in json.load(open(sys.argv[1])):
    source = entry["file"]
    if "/src/nn/kernels/" not in source or "/x86/" in source:
        continue
    words, command, skip = shlex.split(entry["command"]), [], False
    for w in words:
        if skip or w.endswith("ccache"):
            skip = False
            continue
        if w == "-o":
            skip = True
            continue
        command.append(w)
    run = subprocess.run(command + ["-S", "-o", "/dev/null", "-fopt-info-vec-optimized"], cwd=entry["directory"],
                         capture_output=True, text=True)
    if run.returncode:
        sys.exit(f"{source}: the compiler failed:\n{run.stderr[-2000:]}")
    name = source.split("/src/nn/kernels/")[1]
    loops = [l for l in run.stderr.splitlines() if name in l and "loop vectorized" in l]
    widths = sorted(set(re.findall(r"using (\d+) byte vectors", " ".join(loops))), key=int)
    print(f"{name:28s} {len(loops):3d} loops vectorized, vectors of {'/'.join(widths) or '-'} bytes")
PY
