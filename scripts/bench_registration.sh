#!/usr/bin/env bash
# Whole `semap map` runs with ICP poses (decode + registration + labels +
# outputs, wall time of the command) on the real recordings in ../shared/data and a synth walk: ATE/RPE
# against ground truth, frames/s of the run, failed frames. The default method
# runs on every sequence; the PCL methods (100x slower) on princeton-box, or on
# every sequence with --all. Registration-only timings of every method on the
# same frames: build/tests/bench/bench_registration --data ../shared/data
#   scripts/bench_registration.sh [--all] [WORK_DIR]
# SEMAP_BUILD=DIR: the build directory to run (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
all=0; [ "${1:-}" = "--all" ] && { all=1; shift; }
work=${1:-/tmp/semap-registration}
semap=${SEMAP_BUILD:-build}/apps/semap
data=../shared/data
mkdir -p "$work"
[ -f "$work/synth-walk/rgb.txt" ] || $semap synth "$work/synth-walk" --trajectory walk -q > /dev/null
seqs=()
for s in redkitchen icl-livingroom princeton-box; do [ -d "$data/$s" ] && seqs+=("$data/$s"); done
seqs+=("$work/synth-walk")
with_gicp=()
echo "| sequence | method | frames | ATE RMSE [cm] | RPE [cm/s] | RPE [deg/s] | registration [ms/frame] | whole run [frames/s] | failed |"
echo "|---|---|---|---|---|---|---|---|---|"
for seq in "${seqs[@]}"; do
  name=$(basename "$seq")
  for method in projective point-to-plane gicp point-to-point; do
    if [ "$method" != projective ] && [ $all = 0 ] && [ "$name" != princeton-box ]; then continue; fi
    out="$work/out-$name-$method"
    [ "$method" = gicp ] && with_gicp+=("$name")
    echo "    semap map $seq --icp $method --out $out" >&2
    start=$(date +%s.%N)
    $semap map "$seq" --icp "$method" --out "$out" -q > /dev/null
    wall=$(python3 -c "print($(date +%s.%N) - $start)")
    rm -f "$out.ate.json"  # this script's own, maybe from a semap that wrote no marker beside it
    $semap eval trajectory --est "$out/poses.txt" --gt "$seq/groundtruth.txt" --json "$out.ate.json" > /dev/null
    python3 - "$name" "$method" "$out" "$wall" <<'PY'
import csv, json, sys
name, method, out, wall = sys.argv[1:]
s = json.load(open(f"{out}/summary.json"))
e = json.load(open(f"{out}.ate.json"))
rows = list(csv.DictReader(open(f"{out}/registration.csv")))
ms = sum(float(r["elapsed_ms"]) for r in rows) / max(1, len(rows))
f = s["frames"]
print(f"| {name} | {method} | {f['associated']} | {100 * e['ate']['rmse_m']:.2f} | {100 * e['rpe']['trans_rmse_m_per_s']:.2f} | "
      f"{e['rpe']['rot_rmse_deg_per_s']:.2f} | {ms:.1f} | {f['associated'] / float(wall):.1f} | {f['failed_registration']} |")
PY
  done
done

# The two estimates against each other (projective as --est, GICP as --gt):
# when they agree more closely than either agrees with the reference, the
# reference's own error is what separates their ATE.
for name in "${with_gicp[@]}"; do
  a="$work/out-$name-projective"; b="$work/out-$name-gicp"
  rm -f "$work/$name-projective-vs-gicp.json"
  $semap eval trajectory --est "$a/poses.txt" --gt "$b/poses.txt" --json "$work/$name-projective-vs-gicp.json" > /dev/null
  python3 - "$name" "$work/$name-projective-vs-gicp.json" <<'PY'
import json, sys
e = json.load(open(sys.argv[2]))
print(f"# {sys.argv[1]}: projective against GICP: ATE {100 * e['ate']['rmse_m']:.2f} cm, "
      f"RPE {100 * e['rpe']['trans_rmse_m_per_s']:.2f} cm/s {e['rpe']['rot_rmse_deg_per_s']:.2f} deg/s")
PY
done
