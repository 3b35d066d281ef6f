#!/usr/bin/env bash
# Registration: every ICP method and setting on every sequence (the
# recordings in ../shared/data and a synthetic walk), ATE RMSE against
# ground truth and frames/s of the whole run (semap batch's summary). The
# projective method runs with the photometric term auto/off and loop closure
# on/off at its defaults; the PCL methods (point-to-plane, gicp,
# point-to-point) at --icp-voxel 0.05 (their default 0.02 runs at 1-4
# frames/s on 640x480: 45 min for this table; see scripts/bench_registration.sh --all).
# One command: the runs go through one `semap batch`; writes
# WORK_DIR/registration.csv, registration.md and registration.png. ~10 min on 2 cores.
#   scripts/exp_registration.sh [WORK_DIR]    (default /tmp/semap-exp-registration)
# SEMAP_BUILD=DIR the build directory (default build); JOBS=N runs at once (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
data=$(realpath -m ../shared/data)
source scripts/exp_lib.sh
exp_setup "${1:-/tmp/semap-exp-registration}"

seqs=()
for s in redkitchen icl-livingroom princeton-box; do [ -d "$data/$s" ] && seqs+=("$data/$s"); done
[ ${#seqs[@]} -gt 0 ] || echo "# ../shared/data not available: the synthetic walk only" >&2
seqs+=("$(synth synth-walk --trajectory walk --frames 150 --rate 10 --size 320x240)")
exp_begin registration sequence method setting
for seq in "${seqs[@]}"; do
  name=$(basename "$seq")
  for photometric in auto off; do
    for loop in true false; do
      exp_add "$seq" "out/$name-projective-$photometric-$loop" "$name,projective,photometric $photometric loop $loop" \
        --method hysteresis --no-objects --icp projective --photometric "$photometric" --loop-closure "$loop"
    done
  done
  for method in point-to-plane gicp point-to-point; do
    exp_add "$seq" "out/$name-$method" "$name,$method,icp-voxel 0.05" \
      --method hysteresis --no-objects --icp "$method" --icp-voxel 0.05
  done
done
exp_run registration
exp_table registration "$work/registration" frames ate_rmse_m frames_per_s seconds

# The plot: ATE against frames/s, one point per run, one colour per method.
python3 - "$work/registration.csv" "$work/registration-plot.dat" <<'PY'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["status"] == "ok" and r["ate_rmse_m"]]
methods = ["projective", "point-to-plane", "gicp", "point-to-point"]
with open(sys.argv[2], "w") as f:
    for m in methods:
        f.write(f'"{m}"\n')
        for r in rows:
            if r["method"] == m:
                f.write(f'{float(r["frames_per_s"]):.2f},{100 * float(r["ate_rmse_m"]):.3f}\n')
        f.write("\n\n")
PY
exp_plot "$work/registration.png" "set title 'registration: ATE RMSE against whole-run frames/s (every sequence, every setting)';" \
  "set logscale x; set xlabel 'frames/s (log)'; set ylabel 'ATE RMSE [cm]'; set key top right; set grid;" \
  "plot for [i=0:3] '$work/registration-plot.dat' index i using 1:2 with points pointsize 1.5 title columnheader(1)"
echo "# wrote $work/registration.csv, registration.md, registration.png" >&2
cat "$work/registration.md"
