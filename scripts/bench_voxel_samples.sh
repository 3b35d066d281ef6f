#!/usr/bin/env bash
# The ablation of --min-voxel-samples (a voxel of fewer depth samples, at
# 640x480, takes no label): the posts method with ground-truth poses and the
# default refinement on `semap synth` rooms at 640x480 and 5 Hz, at 320x240
# (the threshold scales with the pixel count) and at 15 Hz (three times the
# frames over the same path). Prints one Markdown table: mean IoU and
# instances (gt / predicted / matched) per threshold.
#   scripts/bench_voxel_samples.sh [WORK_DIR]      (default /tmp/semap-voxel-samples)
# Tuned on: the open-office walk at 640x480, 5 Hz. Held out: the rest.
# SEMAP_BUILD=DIR: the build directory to run (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-/tmp/semap-voxel-samples}
semap=${SEMAP_BUILD:-build}/apps/semap
mkdir -p "$work"
source scripts/bench_lib.sh
seqs=(
  "$(synth open-office-walk --scene open-office --trajectory walk --frames 90 --rate 5)"
  "$(synth classroom-walk --scene classroom --trajectory walk --frames 90 --rate 5)"
  "$(synth classroom-walk-320x240 --scene classroom --trajectory walk --frames 90 --rate 5 --size 320x240)"
  "$(synth classroom-walk-15hz --scene classroom --trajectory walk --frames 270 --rate 15)"
  "$(synth kitchen-walk --scene kitchen --seed 3 --trajectory walk --frames 90 --rate 5)"
)
values=(0 2 3 4 8)
header="| sequence |"
rule="|---|"
for k in "${values[@]}"; do header+=" --min-voxel-samples $k |"; rule+="---|"; done
echo "$header"
echo "$rule"
for seq in "${seqs[@]}"; do
  name=$(basename "$seq")
  row="| $name |"
  for k in "${values[@]}"; do
    out="$work/out-$name-$k"
    echo "    semap map $seq --method posts --poses groundtruth --min-voxel-samples $k --out $out" >&2
    $semap map "$seq" --method posts --poses groundtruth --min-voxel-samples "$k" --no-plots --out "$out" -q > /dev/null
    iou=$($semap eval semantic --pred "$out" --gt "$seq" | sed -n 's/^mean IoU \([0-9.]*\).*/\1/p')
    inst=$($semap eval objects --pred "$out" --gt "$seq" | awk '$1 == "total" {print $2 " / " $4 " / " $6}')
    row+=" $iou ($inst) |"
  done
  echo "$row"
done
