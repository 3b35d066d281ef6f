#!/usr/bin/env bash
# The main job on the bundled sample (the paper's experiment: a 360 degree
# turn in 63 frames, known poses): installs dependencies, builds, maps
# data/sample with both methods, scores each against the sample's ground
# truth, and projects the posts map to a 2D grid.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh semap   # the tool only; scripts/test.sh builds the rest
semap=build/apps/semap
# The scores of an earlier run of this script (an older semap wrote them
# without the marker that lets semap replace them).
rm -f out/sample-eval.json out/sample-posts-eval.json
$semap map data/sample --poses groundtruth --out out/sample
$semap eval semantic --pred out/sample --gt data/sample --json out/sample-eval.json
$semap map data/sample --method posts --poses groundtruth --out out/sample-posts
$semap eval semantic --pred out/sample-posts --gt data/sample --json out/sample-posts-eval.json
$semap grid out/sample-posts --out out/sample-grid
echo "outputs: out/sample/ (hysteresis), out/sample-posts/ (posts), out/sample-grid/ (2D grid)"
