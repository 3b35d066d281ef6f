#!/usr/bin/env bash
# libFuzzer run of every parser of outside input (tests/fuzz/fuzz_*.cpp):
# installs what is missing (the build dependencies, clang 14), configures and
# builds build-fuzz/ with clang (-DSEMAP_FUZZ=ON: coverage + ASan + UBSan),
# builds the seed corpus (scripts/fuzz-corpus.sh), runs each target for
# SECONDS (default 60), FUZZ_JOBS at a time (default 2), and prints a table of
# executions, exec/s and findings, also written to FUZZ_REPORT (default
# scripts/fuzz-report.md).
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     e.g. scripts/fuzz.sh 600 pcd ply
# FUZZ_RUNS=N also stops a target after N executions. FUZZ_FORK=1 runs each
# target in libFuzzer's fork mode and keeps going after a finding (so a known
# bug does not end the run). Findings (crash-*,
# timeout-*, oom-*, leak-*) land in build-fuzz/artifacts/<target>/, the full
# log in build-fuzz/logs/<target>.log; reproduce one with
#   build-fuzz/tests/fuzz/fuzz_<target> build-fuzz/artifacts/<target>/crash-...
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
all=(list_file trajectory camera labels detections seven_scenes redwood config pcd ply posts_csv beam_ends_csv classes preset
     network_classes)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
jobs=${FUZZ_JOBS:-2}
report=${FUZZ_REPORT:-scripts/fuzz-report.md}
build=build-fuzz

scripts/install-deps.sh
if ! command -v clang++ > /dev/null || ! dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null | grep -q "ok installed"; then
  as_root=()
  if [ "$(id -u)" -ne 0 ]; then as_root=(sudo); fi
  "${as_root[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev
fi

start=$(date +%s)
mkdir -p $build
CC=clang CXX=clang++ cmake -S . -B $build -DSEMAP_FUZZ=ON -DSEMAP_BUILD_TESTS=OFF -DSEMAP_BUILD_BENCH=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo > $build/build.log 2>&1 || { cat $build/build.log; exit 1; }
cmake --build $build -j"$(nproc)" >> $build/build.log 2>&1 || { tail -50 $build/build.log; exit 1; }
scripts/fuzz-corpus.sh $build/corpus $build/apps/semap
echo "fuzz: built in $(( $(date +%s) - start )) s; ${#targets[@]} targets x ${seconds} s, $jobs at a time"

# Input files go to a directory of this run, removed at the end.
export TMPDIR
TMPDIR=$(mktemp -d "/dev/shm/semap-fuzz-run.XXXXXX" 2>/dev/null || mktemp -d)
trap 'rm -rf "$TMPDIR"' EXIT

run_target() {
  local t=$1 work=$build/work/$1 artifacts=$build/artifacts/$1 log=$build/logs/$1.log
  mkdir -p "$work" "$artifacts" "$build/logs"
  local flags=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
               -artifact_prefix="$artifacts/")
  [ -n "${FUZZ_RUNS:-}" ] && flags+=(-runs="$FUZZ_RUNS")
  [ "${FUZZ_FORK:-0}" = 1 ] && flags+=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  [ -f "$build/dict/$t.dict" ] && flags+=(-dict="$build/dict/$t.dict")
  local before t0 t1
  before=$(find "$artifacts" -type f | wc -l)
  t0=$(date +%s.%N)
  "$build/tests/fuzz/fuzz_$t" "${flags[@]}" "$work" "$build/corpus/$t" > "$log" 2>&1 || true
  t1=$(date +%s.%N)
  # Executions: the final stats, or in fork mode the last "#N: cov: ..." line;
  # exec/s over the process's wall time, start-up and corpus loading included.
  local execs found
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  [ -n "$execs" ] || execs=$(sed -n 's/^#\([0-9]*\): cov:.*/\1/p' "$log" | tail -1)
  found=$(( $(find "$artifacts" -type f | wc -l) - before ))
  printf '| %s | %.0f | %s | %.0f | %s | %s |\n' "$t" "$(echo "$t1 - $t0" | bc)" "${execs:-0}" \
    "$(echo "${execs:-0} / ($t1 - $t0)" | bc -l)" "$(find "$work" -type f | wc -l)" "$found" > "$build/logs/$t.row"
  echo "fuzz: $t done ($(cat "$build/logs/$t.row"))"
}

for t in "${targets[@]}"; do
  [ -x "$build/tests/fuzz/fuzz_$t" ] || { echo "fuzz: no target '$t' (${all[*]})" >&2; exit 2; }
  rm -f "$build/logs/$t.row"
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  run_target "$t" &
done
wait

{
  echo "### libFuzzer, ${seconds} s per target, $jobs at a time ($(date -u +%Y-%m-%d), clang $(clang++ -dumpversion), ASan+UBSan)"
  echo
  echo "\`${FUZZ_RUNS:+FUZZ_RUNS=$FUZZ_RUNS }${FUZZ_FORK:+FUZZ_FORK=$FUZZ_FORK }scripts/fuzz.sh $seconds ${targets[*]}\`"
  echo
  echo "| target | s | executions | exec/s | corpus | finding inputs |"
  echo "|---|---|---|---|---|---|"
  for t in "${targets[@]}"; do cat "$build/logs/$t.row"; done
} > "$report"
echo
cat "$report"
echo
echo "fuzz: total $(( $(date +%s) - start )) s; findings in $build/artifacts/, logs in $build/logs/"
if grep -q '| [1-9][0-9]* |$' "$report"; then exit 1; fi
