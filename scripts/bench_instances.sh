#!/usr/bin/env bash
# How the objects step joins a label's pieces into instances, side by side:
# posts within --object-merge (the posts paper's distance rule) with and
# without --object-box-share (pieces reached by the same detector boxes are
# one object, unless two boxes of one frame each reached one of them) and
# --object-split (a piece two boxes of one frame reached is split) and
# --min-object-score (instances the detector scored low are dropped) and
# --object-look-alike (objects seen under look-alike labels merged), the
# earlier --object-box-share 0.5, --segment-keep-posts 0 and
# --noise-merge 5 --min-voxel-samples 10 (noisy depth joining the surface
# seen before); the last two change the labels too: the last column gives
# the mean IoU with each and with the defaults. Every column but the first
# keeps the defaults of what it does not name. The
# posts method with ground-truth poses, default refinement, on sixteen
# `semap synth` multi-instance rooms. Prints one Markdown table: per setting
# the sum of |count error| over the labels, instances matched / ground truth, the mean
# centroid error of the matched ones and how many of those are within 0.1 m
# (eval objects: ground-truth instances of >= 500 voxels, matched within 0.5 m).
#   scripts/bench_instances.sh [WORK_DIR]      (default /tmp/semap-instances)
# The joins and the split were tuned on the office walk and the classroom
# walk (rows 1-2), the minimum score on the scores of matched and extra
# instances in rows 1-9; rows 10-11 are held out from every choice but the
# look-alike test's two criteria (the box alone was chosen on rows 1-6 and
# 9; the boxes that reached both added on 5-6, 8, 9 and 11), rows 12-16 from
# every choice (first run after all of them).
# SEMAP_BUILD=DIR: the build directory to run (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-/tmp/semap-instances}
semap=${SEMAP_BUILD:-build}/apps/semap
py=/usr/bin/python3
mkdir -p "$work"
source scripts/bench_lib.sh
seqs=(
  "$(synth office-walk --trajectory walk --frames 90 --rate 5)"
  "$(synth classroom-walk --scene classroom --trajectory walk --frames 90 --rate 5)"
  "$(synth open-office-walk --scene open-office --trajectory walk --frames 90 --rate 5)"
  "$(synth kitchen-walk --scene kitchen --seed 3 --trajectory walk --frames 90 --rate 5)"
  "$(synth open-office-spin --scene open-office --rate 5)"
  "$(synth classroom-spin --scene classroom --rate 5)"
  "$(synth classroom-walk-s4 --scene classroom --seed 4 --trajectory walk --frames 90 --rate 5)"
  "$(synth open-office-walk-s6 --scene open-office --seed 6 --trajectory walk --frames 90 --rate 5)"
  "$(synth office-walk-s5 --seed 5 --trajectory walk --frames 90 --rate 5)"
  "$(synth kitchen-walk-s8 --scene kitchen --seed 8 --trajectory walk --frames 90 --rate 5)"
  "$(synth classroom-spin-s3 --scene classroom --seed 3 --rate 5)"
  "$(synth classroom-walk-s11 --scene classroom --seed 11 --trajectory walk --frames 90 --rate 5)"
  "$(synth open-office-spin-s12 --scene open-office --seed 12 --rate 5)"
  "$(synth office-walk-s13 --seed 13 --trajectory walk --frames 90 --rate 5)"
  "$(synth open-office-walk-s14 --scene open-office --seed 14 --trajectory walk --frames 90 --rate 5)"
  "$(synth kitchen-spin-s15 --scene kitchen --seed 15 --rate 5)"
)
settings=(
  "--object-merge 0.2 --object-box-share 0 --min-object-score 0"
  "--object-box-share 0 --min-object-score 0"
  "--object-split 0 --min-object-score 0"
  "--object-split 0.3 --min-object-score 0"
  "--min-object-score 0"
  "--object-look-alike 0"
  "--object-box-share 0.5"
  "--segment-keep-posts 0"
  "--noise-merge 5 --min-voxel-samples 10"
  ""
)
# The settings whose labels differ from the defaults' (the others change
# only the instances): the last column gives their mean IoU and the defaults'.
iou_settings=("--segment-keep-posts 0" "--noise-merge 5 --min-voxel-samples 10" "")
echo "Each cell: sum of |count error| ; matched / ground truth ; mean centroid error [m] ; matched within 0.1 m."
echo
header="| sequence |" rule="|---|"
for s in "${settings[@]}"; do
  if [ -n "$s" ]; then header+=" \`$s\` |"; else header+=" the defaults |"; fi
  rule+="---|"
done
header+=" mean IoU, \`--segment-keep-posts 0\` / \`--noise-merge 5 --min-voxel-samples 10\` / the defaults |" rule+="---|"
echo "$header"
echo "$rule"
totals=() ious=()
for seq in "${seqs[@]}"; do
  name=$(basename "$seq")
  row="| $name |" iou_cell=""
  for i in "${!settings[@]}"; do
    out="$work/out-$name-$i"
    # shellcheck disable=SC2086  # the settings are words
    echo "    semap map $seq --method posts --poses groundtruth ${settings[$i]} --out $out" >&2
    # shellcheck disable=SC2086
    $semap map "$seq" --method posts --poses groundtruth ${settings[$i]} --no-plots --out "$out" -q > /dev/null
    $semap eval objects --pred "$out" --gt "$seq" --json "$out.eval.json" > /dev/null
    cell=$($py - "$out.eval.json" <<'PY'
import json, sys
e = json.load(open(sys.argv[1]))
errors = [m["centroid_error_m"] for label in e["labels"] for m in label["matches"]]
near = sum(1 for x in errors if x < 0.1)
mean = sum(errors) / len(errors) if errors else float("nan")
print(f"{e['abs_count_error']};{e['total']['matched']};{e['total']['gt']};{mean:.3f};{near}")
PY
)
    IFS=';' read -r count matched gt mean near <<< "$cell"
    row+=" $count ; $matched / $gt ; $mean ; $near |"
    if printf '%s\n' "${iou_settings[@]}" | grep -qxF -- "${settings[$i]}"; then
      iou=$($semap eval semantic --pred "$out" --gt "$seq" | sed -n 's/^mean IoU \([0-9.]*\).*/\1/p')
      iou_cell+="${iou_cell:+ / }$iou" ious+=("$iou")
    fi
    totals[$i]="${totals[$i]:-0 0 0 0} $count $matched $gt $near"
    rm -rf "$out"
  done
  echo "$row $iou_cell |"
done
row="| all |"
for i in "${!settings[@]}"; do
  row+=" $(echo "${totals[$i]}" | awk '{ c = m = g = n = 0; for (k = 5; k <= NF; k += 4) { c += $k; m += $(k+1); g += $(k+2); n += $(k+3) }
                                          printf "%d ; %d / %d ; ; %d", c, m, g, n }') |"
done
# ious: one per iou_settings entry per sequence, in order.
row+=" $(printf '%s\n' "${ious[@]}" | awk -v k="${#iou_settings[@]}" '{ v[(NR - 1) % k] += $1 }
                                      END { for (j = 0; j < k; ++j) printf "%s%.4f", j ? " / " : "", v[j] / (NR / k) }') |"
echo "$row"
