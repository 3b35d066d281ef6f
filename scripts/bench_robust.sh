#!/usr/bin/env bash
# Robust registration side by side: whole `semap map` runs with ICP poses
# (outputs written) with and without each of its parts -- the feature front
# end, the photometric term, the degeneracy-aware step, loop closure -- against PCL's GICP (semap's
# frame-to-model loop with --icp gicp) and Open3D's RGB-D odometry (hybrid
# term, scripts/open3d_odometry.py, Debian's python3-open3d), on 5 Hz
# synthetic spins and walks and on the real recordings in ../shared/data.
# Prints one Markdown table: ATE RMSE against groundtruth.txt, failed frames,
# registration ms per frame (semap: registration.csv's elapsed_ms, features
# included; Open3D: its odometry call and image reading), whole-command
# frames/s, loop edges.
#   scripts/bench_robust.sh [--no-open3d] [--no-gicp] [WORK_DIR]
# Tuned on: the office spin and walk (seed 1). Held out: the kitchen scenes
# (seeds 2 and 3) and the real recordings.
# SEMAP_BUILD=DIR: the build directory to run (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
open3d=1; gicp=1
while [[ ${1:-} == --* ]]; do
  case $1 in
    --no-open3d) open3d=0 ;;
    --no-gicp) gicp=0 ;;
    *) echo "bench_robust.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
work=${1:-/tmp/semap-robust}
semap=${SEMAP_BUILD:-build}/apps/semap
py=/usr/bin/python3
data=../shared/data
mkdir -p "$work"
source scripts/bench_lib.sh
seqs=(
  "$(synth spin-office-5hz --rate 5)"
  "$(synth walk-office-5hz --trajectory walk --frames 90 --rate 5)"
  "$(synth spin-kitchen-5hz --scene kitchen --seed 2 --rate 5)"
  "$(synth walk-kitchen-5hz --scene kitchen --seed 3 --trajectory walk --frames 90 --rate 5)"
)
for s in redkitchen icl-livingroom princeton-box; do [ -d "$data/$s" ] && seqs+=("$data/$s"); done

variants=(
  "semap (default)|"
  "semap, loop closure off|--loop-closure off"
  "semap, features off|--features false"
  "semap, photometric off|--photometric off"
  "semap, degeneracy-aware step off|--degeneracy-aware false"
  "semap, all four off (before)|--features false --photometric off --loop-closure off --degeneracy-aware false"
)
[ $gicp = 1 ] && variants+=("PCL GICP (frame to model)|--icp gicp --features false --photometric off --loop-closure off --degeneracy-aware false")

row() {  # NAME VARIANT ATE_M FAILED FRAMES MS FPS LOOPS
  $py -c "import sys; n,v,a,f,fr,ms,fps,l=sys.argv[1:]; print(f'| {n} | {v} | {100*float(a):.2f} | {f}/{fr} | {float(ms):.1f} | {fps} | {l} |')" "$@"
}

echo "| sequence | registration | ATE RMSE [cm] | failed frames | registration [ms/frame] | whole run [frames/s] | loop edges |"
echo "|---|---|---|---|---|---|---|"
for seq in "${seqs[@]}"; do
  name=$(basename "$seq")
  for v in "${variants[@]}"; do
    label=${v%%|*}; flags=${v#*|}
    out="$work/out-$name-$(echo "$label" | tr -c 'a-z0-9' '-')"
    echo "    semap map $seq --method posts $flags --out $out" >&2
    start=$(date +%s.%N)
    # shellcheck disable=SC2086
    $semap map "$seq" --method posts $flags --out "$out" -q > /dev/null
    wall=$($py -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$start" "$(date +%s.%N)")
    rm -f "$out.ate.json"  # this script's own, maybe from a semap that wrote no marker beside it
    $semap eval trajectory --est "$out/poses.txt" --gt "$seq/groundtruth.txt" --json "$out.ate.json" > /dev/null
    read -r ate failed frames ms fps loops < <($py - "$out" "$wall" <<'PY'
import csv, json, sys
out, wall = sys.argv[1], float(sys.argv[2])
s = json.load(open(f"{out}/summary.json"))
e = json.load(open(f"{out}.ate.json"))
rows = list(csv.DictReader(open(f"{out}/registration.csv")))
ms = sum(float(r["elapsed_ms"]) for r in rows) / max(1, len(rows))
f = s["frames"]
print(e["ate"]["rmse_m"], f["failed_registration"], f["associated"], ms, f"{f['associated'] / wall:.1f}",
      s["poses"]["loop_closure"]["loops"])
PY
)
    row "$name" "$label" "$ate" "$failed" "$frames" "$ms" "$fps" "$loops"
  done
  if [ $open3d = 1 ]; then
    # Open3D does not change between runs of this script: its result is kept
    # (delete the directory to measure it again).
    out="$work/out-$name-open3d"
    if [ ! -f "$out/wall_s" ]; then
      mkdir -p "$out"
      echo "    $py scripts/open3d_odometry.py $seq --out $out/poses.txt --json $out/open3d.json" >&2
      start=$(date +%s.%N)
      $py scripts/open3d_odometry.py "$seq" --out "$out/poses.txt" --json "$out/open3d.json" > /dev/null
      $py -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$start" "$(date +%s.%N)" > "$out/wall_s"
    fi
    wall=$(cat "$out/wall_s")
    rm -f "$out.ate.json"  # this script's own, maybe from a semap that wrote no marker beside it
    $semap eval trajectory --est "$out/poses.txt" --gt "$seq/groundtruth.txt" --json "$out.ate.json" > /dev/null
    read -r ate failed frames ms fps < <($py - "$out" "$wall" <<'PY'
import json, sys
out, wall = sys.argv[1], float(sys.argv[2])
o = json.load(open(f"{out}/open3d.json"))
e = json.load(open(f"{out}.ate.json"))
print(e["ate"]["rmse_m"], o["failed"], o["frames"], o["ms_per_frame_median"], f"{o['frames'] / wall:.2f}")
PY
)
    row "$name" "Open3D hybrid odometry (frame to frame)" "$ate" "$failed" "$frames" "$ms" "$fps" "-"
  fi
done

# The posts map on semap's own poses against the same map on ground-truth
# poses: eval semantic aligns the first by the trajectories (--align auto).
echo
echo "| sequence | posts map on | mean IoU |"
echo "|---|---|---|"
for seq in "${seqs[@]}"; do
  name=$(basename "$seq")
  [[ $name == walk-* || $name == spin-* ]] || continue
  gt_out="$work/out-$name-groundtruth-poses"
  $semap map "$seq" --method posts --poses groundtruth --out "$gt_out" -q > /dev/null
  for pair in "semap's ICP poses (default)|$work/out-$name-$(echo "semap (default)" | tr -c 'a-z0-9' '-')" \
              "ground-truth poses|$gt_out"; do
    iou=$($semap eval semantic --pred "${pair#*|}" --gt "$seq" | sed -n 's/^mean IoU \([0-9.]*\).*/\1/p')
    echo "| $name | ${pair%%|*} | $iou |"
  done
done
