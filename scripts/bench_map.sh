#!/usr/bin/env bash
# Mapping throughput and memory with given poses (hysteresis method, 640x480,
# stride 1, 1 cm voxels): renders spin sequences of 63..1000 frames with
# `semap synth` and runs build/tests/bench/bench_map on each in its own
# process (so each peak RSS belongs to one sequence length), with every
# point in its own voxel (--noise-merge 0, the default) and with noisy depth
# joining the surface seen before (--noise-merge 2, and 5).
#   scripts/bench_map.sh [WORK_DIR]      (default /tmp/semap-bench)
# SEMAP_BUILD=DIR: the build directory to run (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-/tmp/semap-bench}
build=${SEMAP_BUILD:-build}
mkdir -p "$work"
for n in 63 250 500 1000; do
  [ -f "$work/spin$n/rgb.txt" ] || "$build/apps/semap" synth "$work/spin$n" --trajectory spin --frames "$n" -q > /dev/null
done
printf "%-12s %-8s %-10s %-12s %-14s %-12s\n" noise-merge frames voxels "frames/s" "integrate ms" "peak MB"
for merge in 0 2 5; do
for n in 63 250 500 1000; do
  reps=5; [ "$n" -gt 63 ] && reps=1
  out=$("$build/tests/bench/bench_map" "$work/spin$n" --reps "$reps" --noise-merge "$merge")
  echo "$out" > "$work/bench_spin$n-merge$merge.txt"
  fps=$(sed -n 's/^frames_per_s_median=\([0-9.]*\).*/\1/p' <<< "$out")
  mem=$(sed -n 's/^peak_rss_mb=\([0-9.]*\).*/\1/p' <<< "$out")
  vox=$(sed -n 's/.*voxels=\([0-9]*\).*/\1/p' <<< "$out")
  integ=$(sed -n 's/^cloud+integrate_ms_per_frame=\([0-9.]*\).*/\1/p' <<< "$out")
  printf "%-12s %-8s %-10s %-12s %-14s %-12s\n" "$merge" "$n" "$vox" "$fps" "$integ" "$mem"
done
done
