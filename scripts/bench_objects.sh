#!/usr/bin/env bash
# The objects step side by side: the posts method with ground-truth poses on
# `semap synth` multi-instance rooms (5 Hz walks of 90 frames and the 63-frame
# spins) and the single-instance office and kitchen walks, labels point by
# point (--refine none) against labels by geometric segments (--refine
# segments, the default). Prints one Markdown table: mean IoU (eval semantic),
# instance counts and centroid errors (eval objects), the objects step's time
# and its cost per million map voxels, and the time of `semap query` on the
# result; then the geometry alone (bench_geometry) on two of the maps.
#   scripts/bench_objects.sh [WORK_DIR]      (default /tmp/semap-objects)
# Tuned on: the office walk and the open-office walk. Held out: the kitchen
# walk, the classroom and both spins.
# SEMAP_BUILD=DIR: the build directory to run (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-/tmp/semap-objects}
build=${SEMAP_BUILD:-build}
semap=$build/apps/semap
py=/usr/bin/python3
mkdir -p "$work"
source scripts/bench_lib.sh
seqs=(
  "$(synth office-walk --trajectory walk --frames 90 --rate 5)"
  "$(synth open-office-walk --scene open-office --trajectory walk --frames 90 --rate 5)"
  "$(synth kitchen-walk --scene kitchen --seed 3 --trajectory walk --frames 90 --rate 5)"
  "$(synth classroom-walk --scene classroom --trajectory walk --frames 90 --rate 5)"
  "$(synth open-office-spin --scene open-office --rate 5)"
  "$(synth classroom-spin --scene classroom --rate 5)"
)
echo "| sequence | labels | mean IoU | instances (gt / predicted / matched) | centroid error mean [m] | objects step [ms] | [ms per M voxels] | query [ms] |"
echo "|---|---|---|---|---|---|---|---|"
for seq in "${seqs[@]}"; do
  name=$(basename "$seq")
  for refine in none segments; do
    out="$work/out-$name-$refine"
    echo "    semap map $seq --method posts --poses groundtruth --refine $refine --out $out" >&2
    $semap map "$seq" --method posts --poses groundtruth --refine "$refine" --out "$out" -q > /dev/null
    iou=$($semap eval semantic --pred "$out" --gt "$seq" | sed -n 's/^mean IoU \([0-9.]*\).*/\1/p')
    rm -f "$out.objects.json"  # this script's own, maybe from a semap that wrote no marker beside it
    $semap eval objects --pred "$out" --gt "$seq" --json "$out.objects.json" > /dev/null
    start=$(date +%s.%N)
    $semap query "$out" --label chair > /dev/null
    query_ms=$($py -c "import sys; print(f'{1000 * (float(sys.argv[2]) - float(sys.argv[1])):.0f}')" "$start" "$(date +%s.%N)")
    $py - "$out" "$name" "$refine" "$iou" "$query_ms" <<'PY'
import json, sys
out, name, refine, iou, query_ms = sys.argv[1:]
s = json.load(open(f"{out}/summary.json"))
e = json.load(open(f"{out}.objects.json"))
t = sum(v for k, v in s["time_ms"].items() if k.startswith("objects_"))
voxels = s["map"]["voxels"]
tot = e["total"]
err = tot.get("mean_centroid_error_m")
err_text = f"{err:.3f}" if err is not None else "-"
print(f"| {name} | {refine} | {iou} | {tot['gt']} / {tot['predicted']} / {tot['matched']} | {err_text} | {t:.0f} | "
      f"{t / (voxels / 1e6):.0f} | {query_ms} |")
PY
  done
done

# The geometry (the map's cells, dominant planes, segments) on one thread,
# against the segments' components with their own hash table.
echo
for name in classroom-walk open-office-walk; do
  echo "\$ $build/tests/bench/bench_geometry $work/out-$name-segments --reps 5"
  "$build/tests/bench/bench_geometry" "$work/out-$name-segments" --reps 5 2> /dev/null | sed 's/^ */# /'
done

# semap query on the objects of a 10 M-point map: the open-office walk's
# objects (refined) tiled on a grid of rooms 20 m apart until they hold 10 M
# points; query reads objects.json only, so its time follows the objects.
big="$work/query-10M"
rm -rf "$big" && mkdir -p "$big"
$py - "$work/out-open-office-walk-segments/objects.json" "$big/objects.json" <<'PY'
import json, sys
objects = json.load(open(sys.argv[1]))["objects"]
per_room = sum(o["points"] for o in objects)
rooms = -(-10_000_000 // per_room)
side = int(rooms ** 0.5) + 1
out, next_id = [], 1
for r in range(rooms):
    dx, dy = 20.0 * (r % side), 20.0 * (r // side)
    for o in objects:
        c = dict(o, id=next_id)
        next_id += 1
        for key in ("centroid", "aabb_min", "aabb_max"):
            c[key] = [o[key][0] + dx, o[key][1] + dy, o[key][2]]
        if "obb" in o:
            c["obb"] = dict(o["obb"], center=[o["obb"]["center"][0] + dx, o["obb"]["center"][1] + dy, o["obb"]["center"][2]])
        out.append(c)
with open(sys.argv[2], "w") as f:
    json.dump({"objects": out}, f)
print(f"{len(out)} objects holding {rooms * per_room / 1e6:.1f} M points ({rooms} rooms)", file=sys.stderr)
PY
echo
echo "| semap query on $(du -h "$big/objects.json" | cut -f1) objects.json ($($py -c "import json,sys; print(len(json.load(open(sys.argv[1]))['objects']))" "$big/objects.json") objects, 10 M points) | median of 5 [ms] |"
echo "|---|---|"
for q in "--label chair" "--near 10,10,0.5 --radius 2" "--label monitor --format json" "--min-points 1000 --format csv"; do
  times=()
  for _ in 1 2 3 4 5; do
    start=$(date +%s.%N)
    $semap query "$big" $q > /dev/null
    times+=("$($py -c "import sys; print(1000 * (float(sys.argv[2]) - float(sys.argv[1])))" "$start" "$(date +%s.%N)")")
  done
  echo "| \`semap query DIR $q\` | $($py -c "import statistics, sys; print(f'{statistics.median(map(float, sys.argv[1:])):.0f}')" "${times[@]}") |"
done
