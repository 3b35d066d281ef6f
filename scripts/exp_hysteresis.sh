#!/usr/bin/env bash
# The hysteresis sweep: Th1 x Th2 x crop box x crop-when, IoU per class and
# mean (semap batch's summary: eval semantic at 3 cm) on synthetic scenes
# with ground-truth poses. The recordings in ../shared/data have poses but no
# labeled ground truth (no gt_labels.pcd), so no IoU can be computed on them.
# One command: the runs go through one `semap batch`; writes
# WORK_DIR/hysteresis.csv, hysteresis.md and hysteresis.png. ~4 min on 2 cores (130 runs).
#   scripts/exp_hysteresis.sh [WORK_DIR] [SIZE]    (default /tmp/semap-exp-hysteresis 320x240)
# SEMAP_BUILD=DIR the build directory (default build); JOBS=N runs at once (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
size=${2:-320x240}
source scripts/exp_lib.sh
exp_setup "${1:-/tmp/semap-exp-hysteresis}"

exp_begin hysteresis scene th1 th2 crop crop_when
for scene in office kitchen; do
  seq=$(synth "$scene" --scene "$scene" --size "$size")
  for th1 in 0.2 0.4 0.6 0.8; do
    for th2 in 0.1 0.2 0.4 0.6; do
      awk "BEGIN { exit !($th2 <= $th1) }" || continue  # Th2 <= Th1
      for crop in none aabb-exit aabb-always obb-exit obb-always; do
        box=${crop%%-*} when=${crop#*-}
        [ "$crop" = none ] && when=exit  # without a box, crop-when changes nothing
        exp_add "$seq" "out/$scene-$th1-$th2-$crop" "$scene,$th1,$th2,$box,$when" \
          --poses groundtruth --method hysteresis --th1 "$th1" --th2 "$th2" --crop "$box" --crop-when "$when"
      done
    done
  done
done
exp_run hysteresis
exp_table hysteresis "$work/hysteresis" mean_iou 'iou_*' seconds

# The plot: mean IoU over the scenes per (Th1, Th2), one bar per crop setting.
python3 - "$work/hysteresis.csv" "$work/hysteresis-plot.csv" <<'PY'
import csv, sys, statistics
rows = list(csv.DictReader(open(sys.argv[1])))
crops = ["none", "aabb-exit", "aabb-always", "obb-exit", "obb-always"]
pairs = sorted({(r["th1"], r["th2"]) for r in rows})
with open(sys.argv[2], "w") as f:
    f.write("th1/th2," + ",".join(crops) + "\n")
    for th1, th2 in pairs:
        cells = []
        for c in crops:
            v = [float(r["mean_iou"]) for r in rows if (r["th1"], r["th2"]) == (th1, th2)
                 and (r["crop"] if r["crop"] == "none" else f'{r["crop"]}-{r["crop_when"]}') == c and r["mean_iou"]]
            cells.append(f"{statistics.mean(v):.4f}" if v else "")
        f.write(f"{th1}/{th2}," + ",".join(cells) + "\n")
best = max((r for r in rows if r["mean_iou"]), key=lambda r: float(r["mean_iou"]))
print(f"# best: {best['scene']} th1 {best['th1']} th2 {best['th2']} crop {best['crop']} {best['crop_when']}: "
      f"mean IoU {best['mean_iou']}", file=sys.stderr)
PY
exp_plot "$work/hysteresis.png" "set title 'hysteresis: mean IoU over office and kitchen ($size, ground-truth poses)';" \
  "set style data histogram; set style histogram clustered gap 1; set style fill solid 0.8; set key outside right top; set xtics rotate by -45;" \
  "set ylabel 'mean IoU'; set xlabel 'Th1/Th2'; set yrange [0:*]; set key autotitle columnhead;" \
  "plot for [i=2:6] '$work/hysteresis-plot.csv' using i:xtic(1)"
echo "# wrote $work/hysteresis.csv, hysteresis.md, hysteresis.png" >&2
cat "$work/hysteresis.md"
