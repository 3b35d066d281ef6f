#!/usr/bin/env bash
# --noise-merge 0 (every point into its own voxel, the default) against 2
# (a point whose voxel is empty joins a voxel seen before on its ray within
# 2 sigma of the depth noise): the whole `semap map` command with the posts
# method on ground-truth poses, on `semap synth` rooms at 640x480 and 5 Hz.
# Prints one Markdown table: voxels, mean IoU (eval semantic), wall time and
# peak RSS of the command, per setting.
#   scripts/bench_noise_merge.sh [WORK_DIR]      (default /tmp/semap-noise-merge)
# Nothing was tuned on these rooms: 2 sigma was set from the noise model, and
# the only alternative tried (half-voxel steps along the ray) was compared on
# all four.
# SEMAP_BUILD=DIR: the build directory to run (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-/tmp/semap-noise-merge}
semap=${SEMAP_BUILD:-build}/apps/semap
mkdir -p "$work"
source scripts/bench_lib.sh
seqs=(
  "$(synth office-spin --scene office)"
  "$(synth kitchen-spin --scene kitchen)"
  "$(synth open-office-spin --scene open-office)"
  "$(synth classroom-walk --scene classroom --trajectory walk --frames 90 --rate 5)"
)
echo "| sequence | voxels (0 / 2) | mean IoU (0 / 2) | wall [s] (0 / 2) | peak RSS [MB] (0 / 2) |"
echo "|---|---|---|---|---|"
for seq in "${seqs[@]}"; do
  name=$(basename "$seq")
  voxels=() iou=() wall=() rss=()
  for k in 0 2; do
    out="$work/out-$name-$k"
    echo "    semap map $seq --method posts --poses groundtruth --noise-merge $k --out $out" >&2
    read -r w m < <({ /usr/bin/time -f '%e %M' "$semap" map "$seq" --method posts --poses groundtruth \
      --noise-merge "$k" --out "$out" -q > /dev/null; } 2>&1 | tail -1)
    wall+=("$w") rss+=("$((m / 1024))")
    iou+=("$("$semap" eval semantic --pred "$out" --gt "$seq" | sed -n 's/^mean IoU \([0-9.]*\).*/\1/p')")
    voxels+=("$(python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['map']['voxels'])" "$out/summary.json")")
  done
  echo "| $name | ${voxels[0]} / ${voxels[1]} | ${iou[0]} / ${iou[1]} | ${wall[0]} / ${wall[1]} | ${rss[0]} / ${rss[1]} |"
done
