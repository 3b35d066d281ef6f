#!/usr/bin/env bash
# Configures and builds semap (Release) into build/ with both cores.
# scripts/build.sh            builds everything (tool, tests, benchmarks)
# scripts/build.sh semap      builds only the named targets (the tool: ~1/3 of the time)
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > build.log 2>&1 || { cat build.log; exit 1; }
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j"$(nproc)" "${targets[@]}"
