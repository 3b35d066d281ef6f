#!/usr/bin/env bash
# The method comparison: hysteresis against posts x influence formula x
# radius x beams x label refinement (the objects step's --refine), IoU per
# class and mean (semap batch's summary: eval semantic at 3 cm) on synthetic
# scenes with ground-truth poses (the recordings in ../shared/data have no
# labeled ground truth). One command: the runs go through one `semap batch`;
# writes WORK_DIR/methods.csv, methods.md and methods.png. ~5 min on 2 cores.
#   scripts/exp_methods.sh [WORK_DIR] [SIZE]    (default /tmp/semap-exp-methods 320x240)
# SEMAP_BUILD=DIR the build directory (default build); JOBS=N runs at once (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
size=${2:-320x240}
source scripts/exp_lib.sh
exp_setup "${1:-/tmp/semap-exp-methods}"

exp_begin methods scene method influence radius_m beams refine
for scene in office kitchen; do
  seq=$(synth "$scene" --scene "$scene" --size "$size")
  exp_add "$seq" "out/$scene-hysteresis" "$scene,hysteresis,,,," --poses groundtruth --method hysteresis
  for influence in linear gaussian; do
    for radius in 0.05 0.1 0.2; do
      for beams in 1 9; do
        for refine in segments none; do
          exp_add "$seq" "out/$scene-posts-$influence-$radius-$beams-$refine" \
            "$scene,posts,$influence,$radius,$beams,$refine" --poses groundtruth --method posts \
            --influence "$influence" --radius "$radius" --beams "$beams" --refine "$refine"
        done
      done
    done
  done
done
exp_run methods
exp_table methods "$work/methods" mean_iou 'iou_*' seconds

# The plot: mean IoU of every setting, one bar per scene.
python3 - "$work/methods.csv" "$work/methods-plot.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
scenes = sorted({r["scene"] for r in rows})
label = lambda r: "hysteresis" if r["method"] == "hysteresis" else \
    f'{r["influence"][0]} D{r["radius_m"]} K{r["beams"]} {"seg" if r["refine"] == "segments" else "pts"}'
configs = []
for r in rows:
    if label(r) not in configs:
        configs.append(label(r))
with open(sys.argv[2], "w") as f:
    f.write("setting," + ",".join(scenes) + "\n")
    for c in configs:
        f.write(c + "," + ",".join(next((r["mean_iou"] for r in rows if label(r) == c and r["scene"] == s), "")
                                   for s in scenes) + "\n")
for s in scenes:
    best = max((r for r in rows if r["scene"] == s and r["mean_iou"]), key=lambda r: float(r["mean_iou"]))
    hyst = next(r for r in rows if r["scene"] == s and r["method"] == "hysteresis")
    print(f"# {s}: hysteresis {hyst['mean_iou']}, best {label(best)} {best['mean_iou']}", file=sys.stderr)
PY
exp_plot "$work/methods.png" "set title 'hysteresis vs posts (l/g = linear/gaussian, D radius [m], K beams, seg/pts refinement)';" \
  "set style data histogram; set style histogram clustered gap 1; set style fill solid 0.8; set key top center horizontal;" \
  "set ylabel 'mean IoU'; set yrange [0:0.85]; set xtics rotate by -60; set bmargin 7; set key autotitle columnhead;" \
  "plot for [i=2:3] '$work/methods-plot.csv' using i:xtic(1)"
echo "# wrote $work/methods.csv, methods.md, methods.png" >&2
cat "$work/methods.md"
