#!/usr/bin/env bash
# semap batch -j 2 against -j 1 on six synthetic sequences (spins and walks
# of the four scenes, 320x240, ICP poses, the default hysteresis method):
# wall time of the whole batch, REPS runs of each alternating, the medians
# and their ratio, and the CPU time each took (user + system: CPU / wall is
# how many cores it kept busy). Prints a Markdown table and the commands.
#   scripts/bench_batch.sh [WORK_DIR] [REPS]    (default /tmp/semap-bench-batch 3)
# SEMAP_BUILD=DIR: the build directory to run (default build); KEEP_OUTPUTS=1 keeps the map results.
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${2:-3}
source scripts/exp_lib.sh
exp_setup "${1:-/tmp/semap-bench-batch}"

: > "$work/six.manifest"
for spec in "office-spin|--scene office" "kitchen-spin|--scene kitchen" "open-office-spin|--scene open-office" \
            "classroom-spin|--scene classroom" "office-walk|--scene office --trajectory walk --frames 120" \
            "kitchen-walk|--scene kitchen --trajectory walk --frames 120"; do
  name=${spec%%|*} flags=${spec#*|}
  # shellcheck disable=SC2086
  seq=$(synth "$name" $flags --size 320x240)
  echo "$seq out/$name -q" >> "$work/six.manifest"
done
echo "# load average at the start: $(cut -d' ' -f1-3 /proc/loadavg), nproc $(nproc)"
echo "\$ semap batch $work/six.manifest -j 1 --summary $work/j1.csv"
echo "\$ semap batch $work/six.manifest -j 2 --summary $work/j2.csv"
echo
echo "| run | -j 1 [s] | -j 1 CPU [s] | -j 2 [s] | -j 2 CPU [s] | load before |"
echo "|---|---|---|---|---|---|"
# timed N: "wall cpu" of semap batch -j N (its children included).
timed() {
  { /usr/bin/time -f '%e %U %S' "$semap" batch "$work/six.manifest" -j "$1" -q --summary "$work/j$1.csv" > /dev/null; } 2>&1 |
    tail -1 | awk '{ printf "%s %.2f", $1, $2 + $3 }'
}
j1=() j2=()
for rep in $(seq 1 "$reps"); do
  load=$(cut -d' ' -f1 /proc/loadavg)
  read -r t1 c1 <<< "$(timed 1)"
  read -r t2 c2 <<< "$(timed 2)"
  j1+=("$t1") j2+=("$t2")
  echo "| $rep | $t1 | $c1 | $t2 | $c2 | $load |"
done
median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
m1=$(median "${j1[@]}") m2=$(median "${j2[@]}")
echo "| **median** | **$m1** | | **$m2** | | |"
echo
echo "-j 2 / -j 1 = $(awk -v a="$m2" -v b="$m1" 'BEGIN { printf "%.3f", a / b }') (median of $reps runs each; load average at the end: $(cut -d' ' -f1-3 /proc/loadavg))"
[ "${KEEP_OUTPUTS:-0}" = 1 ] || rm -rf "$work/out"  # six map results: about 1 GB
