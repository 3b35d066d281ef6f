#!/usr/bin/env bash
# The main job on the bundled sample: installs dependencies, builds, maps
# data/sample with the hysteresis method and scores it against its ground
# truth.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
build/apps/semap map data/sample --out out/sample
build/apps/semap eval semantic --pred out/sample --gt data/sample --json out/sample/eval.json
