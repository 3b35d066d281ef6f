#!/usr/bin/env bash
# Semantic accuracy of both methods on synthetic scenes with ground-truth
# poses: hysteresis (paper settings) against posts with 1 or KxK beams and
# both influence formulas. Prints one markdown table per scene (IoU per class,
# eval semantic at 3 cm) and the command of each run.
#   scripts/bench_accuracy.sh [WORK_DIR] [SIZE]     (default /tmp/semap-accuracy 640x480)
# SEMAP_BUILD=DIR: the build directory to run (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-/tmp/semap-accuracy}
size=${2:-640x480}
semap=${SEMAP_BUILD:-build}/apps/semap
mkdir -p "$work"
[ -f "$work/spin/rgb.txt" ] || $semap synth "$work/spin" --size "$size" -q > /dev/null
[ -f "$work/walk/rgb.txt" ] || $semap synth "$work/walk" --trajectory walk --size "$size" -q > /dev/null
configs=(
  "hysteresis|--method hysteresis"
  "posts linear 9x9|--method posts --beams 9 --influence linear"
  "posts gaussian 9x9|--method posts --beams 9 --influence gaussian"
  "posts linear 1|--method posts --beams 1 --influence linear"
  "posts gaussian 1|--method posts --beams 1 --influence gaussian"
)
for scene in spin walk; do
  echo "### $scene ($size, ground-truth poses, eval semantic --tolerance 0.03)"
  names=()
  for c in "${configs[@]}"; do
    name=${c%%|*}; flags=${c#*|}
    out="$work/out-$scene-${name// /-}"
    echo "    semap map $work/$scene --poses groundtruth $flags --out $out" >&2
    $semap map "$work/$scene" --poses groundtruth $flags --out "$out" -q > /dev/null
    rm -f "$out.eval.json"  # this script's own, maybe from a semap that wrote no marker beside it
    $semap eval semantic --pred "$out" --gt "$work/$scene" --json "$out.eval.json" > /dev/null
    names+=("$name")
  done
  python3 - "$work" "$scene" "${names[@]}" <<'PY'
import json, sys
work, scene, names = sys.argv[1], sys.argv[2], sys.argv[3:]
evals = [json.load(open(f"{work}/out-{scene}-{n.replace(' ', '-')}.eval.json")) for n in names]
classes = [c["name"] for c in evals[0]["classes"]]
print("| class | " + " | ".join(names) + " |")
print("|---|" + "---|" * len(names))
for i, c in enumerate(classes):
    print(f"| {c} | " + " | ".join(f"{e['classes'][i]['iou']:.3f}" for e in evals) + " |")
print("| **mean IoU** | " + " | ".join(f"**{e['mean_iou']:.3f}**" for e in evals) + " |")
print()
PY
done
