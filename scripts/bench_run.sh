#!/usr/bin/env bash
# The whole `semap map` command as the user sees it: each run is timed as a
# process (decoding, registration, labels, objects step, pictures and every
# output file written) with /usr/bin/time, which also gives its peak RSS.
# Runs are interleaved over the rows (rep 1 of every row, then rep 2, ...)
# so that the machine's load falls on all of them alike. Prints one Markdown
# table: best and median wall time, frames/s of the median, peak RSS (the
# largest of the reps) and the median time of each stage from summary.json.
#   scripts/bench_run.sh [WORK_DIR]      (default /tmp/semap-run)
# REPS=N runs per row (default 3); SEMAP_BUILD=DIR the build directory
# (default build); EXTRA="--flag value" added to every command (an A/B run:
# the same rows with and without a flag). Synthetic rows: `semap synth`
# 640x480 spins of 63 frames (office, as the issue's user tried; kitchen,
# seed 2). Real rows need ../shared/data (skipped without it).
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-/tmp/semap-run}
semap=${SEMAP_BUILD:-build}/apps/semap
reps=${REPS:-3}
extra=${EXTRA:-}
py=/usr/bin/python3
data=../shared/data
mkdir -p "$work"
source scripts/bench_lib.sh

office=$(synth spin-office --trajectory spin --frames 63)
kitchen=$(synth spin-kitchen --scene kitchen --seed 2 --trajectory spin --frames 63)
# name | sequence | flags
rows=(
  "office spin, hysteresis, ground-truth poses|$office|--method hysteresis --poses groundtruth"
  "office spin, posts, ground-truth poses|$office|--method posts --poses groundtruth"
  "office spin, posts, ICP poses|$office|--method posts"
  "kitchen spin, hysteresis, ground-truth poses|$kitchen|--method hysteresis --poses groundtruth"
  "kitchen spin, posts, ground-truth poses|$kitchen|--method posts --poses groundtruth"
)
for seq in redkitchen icl-livingroom princeton-box; do
  if [ -f "$data/$seq/rgb.txt" ]; then
    rows+=("$seq, posts, ICP poses|$data/$seq|--method posts")
    [ "$seq" = redkitchen ] && rows+=("$seq, hysteresis, ICP poses|$data/$seq|--method hysteresis")
  else
    echo "bench_run.sh: $data/$seq not found: its rows are skipped" >&2
  fi
done

for rep in $(seq 1 "$reps"); do
  for i in "${!rows[@]}"; do
    IFS='|' read -r name seq flags <<< "${rows[$i]}"
    out="$work/out-$i"
    rm -rf "$out"
    echo "    [$rep/$reps] semap map $seq $flags $extra --out $out" >&2
    # shellcheck disable=SC2086  # the flags are words
    /usr/bin/time -f "%e %M" -o "$work/time-$i-$rep" $semap map "$seq" $flags $extra --out "$out" -q > /dev/null
    cp "$out/summary.json" "$work/summary-$i-$rep.json"
  done
done

$py - "$work" "$reps" "${rows[@]}" <<'PY'
import json, statistics, sys
work, reps, rows = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
stages = [("decode+register", ["register", "wait_for_decode_and_registration"]), ("cloud", ["cloud"]),
          ("integrate", ["integrate"]), ("labels", ["labels"]),
          ("objects", ["objects_planes", "objects_segments", "objects_refine", "objects_objects"]),
          ("loop closure", ["loop_closure", "rebuild_map"]), ("write", ["write_outputs"])]
print("| run | frames | best [s] | median [s] | frames/s (median) | peak RSS [MB] | "
      + " | ".join(f"{s} [ms]" for s, _ in stages) + " |")
print("|---|---|---|---|---|---|" + "---|" * len(stages))
for i, row in enumerate(rows):
    name = row.split("|")[0]
    times, rss, per_stage, frames = [], [], {s: [] for s, _ in stages}, 0
    for rep in range(1, reps + 1):
        wall, kb = open(f"{work}/time-{i}-{rep}").read().split()[-2:]
        times.append(float(wall))
        rss.append(int(kb) / 1024)
        s = json.load(open(f"{work}/summary-{i}-{rep}.json"))
        frames = s["frames"]["integrated"]
        for stage, keys in stages:
            per_stage[stage].append(sum(s["time_ms"].get(k, 0.0) for k in keys))
    median = statistics.median(times)
    print(f"| {name} | {frames} | {min(times):.2f} | {median:.2f} | {frames / median:.1f} | {max(rss):.0f} | "
          + " | ".join(f"{statistics.median(per_stage[s]):.0f}" for s, _ in stages) + " |")
PY
