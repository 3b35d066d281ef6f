#!/usr/bin/env bash
# --noise-merge 0 (every point into its own voxel, the default) against a
# point whose voxel is empty joining a voxel seen before on its ray: within 2
# sigma of the depth noise with --min-voxel-samples 6 (merged voxels gather
# more samples, so the noise filter's default of 3 passes more spill), and
# within 5 sigma (where the map stops growing with the frames) with the
# default 3 and with 10 samples: the whole `semap map` command with the posts
# method on ground-truth poses, on `semap synth` rooms at 640x480 and 5 Hz.
# Prints one Markdown table: voxels, mean IoU (eval semantic), wall time and
# peak RSS of the command, per setting.
#   scripts/bench_noise_merge.sh [WORK_DIR]      (default /tmp/semap-noise-merge)
# Tuned on the first four rooms: 2 sigma was set from the noise model and 6
# samples was the best of 4 / 6 / 8 / 12 with --noise-merge 2 (with the
# search in steps of one voxel, before it visited every voxel the ray
# crosses). 5 sigma is the band's upper bound, set by the memory of long
# spins (scripts/bench_map.sh); 10 samples the better of 3 / 6 / 10 on six
# walks and spins of bench_instances.sh (the default seeds), three of them
# the scenes and trajectories of rows 3, 4 and 7. Rows 5-6 and 8-11 (other
# seeds) are held out from every choice.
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
  "$(synth office-walk-s5 --scene office --trajectory walk --frames 90 --rate 5 --seed 5)"
  "$(synth kitchen-walk-s3 --scene kitchen --trajectory walk --frames 90 --rate 5 --seed 3)"
  "$(synth open-office-walk --scene open-office --trajectory walk --frames 90 --rate 5)"
  "$(synth classroom-spin-s2 --scene classroom --seed 2)"
  "$(synth kitchen-walk-s8 --scene kitchen --trajectory walk --frames 90 --rate 5 --seed 8)"
  "$(synth office-spin-s7 --scene office --seed 7)"
  "$(synth open-office-walk-s9 --scene open-office --trajectory walk --frames 90 --rate 5 --seed 9)"
)
settings=("--noise-merge 0" "--noise-merge 2 --min-voxel-samples 6" "--noise-merge 5"
          "--noise-merge 5 --min-voxel-samples 10")
echo "Each cell: ${settings[0]} / ${settings[1]} / ${settings[2]} / ${settings[3]}."
echo "Rows 1-4 chose the 2-sigma settings; rows 5-6 and 8-11 are held out from every choice."
echo
echo "| sequence | voxels | mean IoU | wall [s] | peak RSS [MB] |"
echo "|---|---|---|---|---|"
join() { local IFS=/; echo "$*" | sed 's|/| / |g'; }  # "a / b / c"
sums=(0 0 0 0)
for seq in "${seqs[@]}"; do
  name=$(basename "$seq")
  voxels=() iou=() wall=() rss=()
  for k in 0 1 2 3; do
    out="$work/out-$name-$k"
    echo "    semap map $seq --method posts --poses groundtruth ${settings[$k]} --out $out" >&2
    # shellcheck disable=SC2086
    read -r w m < <({ /usr/bin/time -f '%e %M' "$semap" map "$seq" --method posts --poses groundtruth \
      ${settings[$k]} --out "$out" -q > /dev/null; } 2>&1 | tail -1)
    wall+=("$w") rss+=("$((m / 1024))")
    iou+=("$("$semap" eval semantic --pred "$out" --gt "$seq" | sed -n 's/^mean IoU \([0-9.]*\).*/\1/p')")
    voxels+=("$(python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['map']['voxels'])" "$out/summary.json")")
  done
  for k in 0 1 2 3; do sums[k]=$(awk -v a="${sums[k]}" -v b="${iou[k]}" 'BEGIN { print a + b }'); done
  echo "| $name | $(join "${voxels[@]}") | $(join "${iou[@]}") | $(join "${wall[@]}") | $(join "${rss[@]}") |"
done
means=()
for k in 0 1 2 3; do means+=("$(awk -v a="${sums[k]}" -v n=${#seqs[@]} 'BEGIN { printf "%.3f", a / n }')"); done
echo "| mean of the ${#seqs[@]} | | $(join "${means[@]}") | | |"
