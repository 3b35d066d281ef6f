#!/usr/bin/env bash
# Measures semap's benchmarks again and rewrites their blocks in
# scripts/benchmark-report.md (the text between `<!-- begin NAME: ... -->` and
# `<!-- end NAME -->`); the hand-written notes around the blocks stay. Each
# block gets the command, the date, nproc, the CPU, the load and the git commit.
# Runs the scripts and programs the report quotes: scripts/bench_accuracy.sh,
# scripts/bench_registration.sh, scripts/bench_map.sh and build/tests/bench/*.
#
#   scripts/bench_report.sh [--work DIR] [SECTION...]   (default: every section)
#
# Sections, in the report's order:
#   accuracy            bench_accuracy.sh 640x480 + hysteresis crop options
#   registration        bench_registration.sh (PCL methods on princeton-box; 44 s)
#   registration-all    bench_registration.sh --all (every method everywhere; 45 min)
#   registration-alone  bench_registration --data ../shared/data
#   robust              bench_robust.sh (5 Hz synthetic spins and walks + the recordings, each part on/off,
#                       PCL GICP, Open3D odometry; about 40 min, Open3D most of it)
#   objects             bench_objects.sh (posts labels point by point vs by segments, instances; 5 min)
#   instances           bench_instances.sh (how pieces are joined into instances, ten settings on sixteen rooms; 8 min)
#   voxel-samples       bench_voxel_samples.sh (--min-voxel-samples 0..8 on five rooms; 15 min)
#   noise-merge         bench_noise_merge.sh (--noise-merge and --segment-post-share on eleven rooms; 6 min)
#   run                 bench_run.sh (the whole semap map command on spins and the recordings, 3 reps
#                       or REPS=N; 4 min)
#   write               bench_cloud_write (PCD/PLY writers against PCL's on a 5 M-point cloud; 1 min)
#   map                 bench_map.sh (spins of 63..1000 frames)
#   integrate           bench_integrate (a 63-frame office spin into the voxel map, against a flat hash and PCL's VoxelGrid; 2 min)
#   influence           bench_influence --reps 5
#   network             bench_network --reps 5 (networks alone, inline runs, reproduced tables; 5 min)
#   grid                semap_tests --gtest_filter='Grid.*'
#   batch               bench_batch.sh (semap batch -j 2 against -j 1 on six sequences, 3 reps; 5 min)
#   exp-hysteresis      exp_hysteresis.sh (Th1 x Th2 x crop box x crop-when on two synthetic rooms; 4 min)
#   exp-methods         exp_methods.sh (hysteresis vs posts x influence x radius x beams x refinement; 5 min)
#   exp-registration    exp_registration.sh (every ICP method and setting on every sequence; 10 min)
# The registration and network sections need ../shared/data (and ../shared/models); without it they say
# "skipped: ../shared/data not available".
#
# Environment: SEMAP_BUILD=DIR the build directory to run (default build);
# WORK_DIR=DIR sequences and outputs (default /tmp/semap-report; --work wins);
# REPORT=FILE the report to rewrite (default scripts/benchmark-report.md).
set -euo pipefail
cd "$(dirname "$0")/.."

all_sections=(accuracy registration registration-all registration-alone robust objects instances voxel-samples noise-merge run write map integrate influence network grid batch exp-hysteresis exp-methods exp-registration)
build=${SEMAP_BUILD:-build}
work=${WORK_DIR:-/tmp/semap-report}
report=${REPORT:-scripts/benchmark-report.md}
data=../shared/data
semap=$build/apps/semap

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; }

sections=()
while [ $# -gt 0 ]; do
  case $1 in
    -h|--help) usage; exit 0 ;;
    --work) [ $# -ge 2 ] || { echo "bench_report.sh: --work needs a directory" >&2; exit 2; }
            work=$2; shift 2 ;;
    --work=*) work=${1#--work=}; shift ;;
    *) [[ " ${all_sections[*]} " == *" $1 "* ]] || { echo "bench_report.sh: unknown section '$1' (sections: ${all_sections[*]})" >&2; exit 2; }
       sections+=("$1"); shift ;;
  esac
done
every=0
[ ${#sections[@]} -eq 0 ] && { sections=("${all_sections[@]}"); every=1; }
# Run the requested sections in the report's order, each once.
ordered=()
for s in "${all_sections[@]}"; do [[ " ${sections[*]} " == *" $s "* ]] && ordered+=("$s"); done

# --- what each section needs ------------------------------------------------
needs() {
  case $1 in
    accuracy|registration|registration-all) echo "$semap" ;;
    registration-alone) echo "$build/tests/bench/bench_registration" ;;
    robust|objects|instances|voxel-samples|noise-merge) echo "$semap" ;;
    run) echo "$semap" ;;
    write) echo "$build/tests/bench/bench_cloud_write" ;;
    map) echo "$semap $build/tests/bench/bench_map" ;;
    integrate) echo "$semap $build/tests/bench/bench_integrate" ;;
    influence) echo "$build/tests/bench/bench_influence" ;;
    network) echo "$semap $build/tests/bench/bench_network" ;;
    grid) echo "$build/tests/semap_tests" ;;
    batch|exp-*) echo "$semap" ;;
  esac
}
needs_data() { [[ $1 == registration* || $1 == network ]]; }
have_data() { [ -d "$data" ]; }

missing=0
for s in "${ordered[@]}"; do
  needs_data "$s" && ! have_data && continue
  for bin in $(needs "$s"); do
    if [ ! -x "$bin" ]; then
      echo "bench_report.sh: section $s needs $bin: cmake --build $build --target $(basename "$bin")" >&2
      missing=1
    fi
  done
done
[ $missing = 0 ] || exit 1

mkdir -p "$work/report"
work=$(cd "$work" && pwd)

# --- formatting helpers -------------------------------------------------------
# The benchmarks' "# note" and "$ command" lines become list items; tables,
# headings and text pass; a blank line separates a table from what follows.
md_lines() {
  awk '
    /^\|/ { if (mode == "list" || mode == "text") print ""; print; mode = "table"; next }
    /^\$ / { if (mode == "table") print ""; print "- `" $0 "`"; mode = "list"; next }
    /^# / { if (mode == "table") print ""; sub(/^# /, ""); print "- " $0; mode = "list"; next }
    /^$/ { print; mode = ""; next }
    { if (mode == "table" || mode == "list") print ""; print; mode = "text" }'
}

fenced() { echo '```'; cat; echo '```'; }


measured_line() {
  local commit dirty cpu
  commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
  # Anything changed in the tree but the report itself.
  dirty=$(git status --porcelain 2>/dev/null | grep -vF " ${report#./}" | head -1 || true)
  [ -n "$dirty" ] && commit="$commit + uncommitted changes"
  cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'), nproc $(nproc), ${cpu:-unknown CPU}, commit $commit, load average $(cut -d' ' -f1-3 /proc/loadavg) at the start"
}

header_line() {
  local os mem pcl cv build_type
  os=$(. /etc/os-release 2>/dev/null && echo "$PRETTY_NAME")
  mem=$(awk '/^MemTotal/ { printf "%.0f GB", $2 / 1024 / 1024 }' /proc/meminfo)
  pcl=$(dpkg-query -W -f='${Version}' libpcl-dev 2>/dev/null | cut -d+ -f1 || true)
  cv=$(dpkg-query -W -f='${Version}' libopencv-dev 2>/dev/null | cut -d+ -f1 || true)
  build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt" 2>/dev/null)
  echo "**Measured** on $(date -u '+%Y-%m-%d') by \`scripts/bench_report.sh\`: ${os:-unknown OS}, $(nproc) cores, $mem," \
       "PCL ${pcl:-?}, OpenCV ${cv:-?}, ${build_type:-unknown} build in \`$build\`; each block states its own date, load and commit."
}

# --- the sections: each prints its block's body on stdout -------------------
# They print their commands with `cmd`, as run from the repository's root.
cmd() {
  local prefix=""
  [ "$build" != build ] && [[ $1 == scripts/* ]] && prefix="SEMAP_BUILD=$build "
  echo "command: \`$prefix$*\`  "
}

section_accuracy() {
  local w=$work/accuracy spin=$work/accuracy/spin
  cmd scripts/bench_accuracy.sh "$w" 640x480
  echo "measured: $(measured_line)"
  echo
  scripts/bench_accuracy.sh "$w" 640x480 | md_lines
  echo "### hysteresis options (spin, 640x480, ground-truth poses, eval semantic --tolerance 0.03)"
  echo "\`semap map $spin --poses groundtruth --method hysteresis OPTIONS --out OUT; semap eval semantic --pred OUT --gt $spin --tolerance 0.03\`, mean IoU:"
  echo
  echo "| hysteresis options | mean IoU |"
  echo "|---|---|"
  local opts out iou name
  for opts in "" "--crop-when always" "--crop obb" "--crop obb --crop-when always" "--crop none"; do
    out="$w/out-spin-hysteresis-options${opts// /_}"
    echo "    semap map $spin --poses groundtruth --method hysteresis $opts --out $out" >&2
    # shellcheck disable=SC2086
    "$semap" map "$spin" --poses groundtruth --method hysteresis $opts --out "$out" -q > /dev/null
    "$semap" eval semantic --pred "$out" --gt "$spin" --tolerance 0.03 --json "$out.eval.json" > /dev/null
    iou=$(python3 -c 'import json, sys; print("%.3f" % json.load(open(sys.argv[1]))["mean_iou"])' "$out.eval.json")
    if [ -z "$opts" ]; then name='`(defaults)`: crop aabb on exit'; else name="\`$opts\`"; fi
    echo "| $name | $iou |"
  done
}

section_registration() {
  cmd scripts/bench_registration.sh "$work/registration"
  echo "measured: $(measured_line)"
  echo
  if ! have_data; then echo "skipped: $data not available"; return; fi
  scripts/bench_registration.sh "$work/registration" | md_lines
}

section_registration-all() {
  cmd scripts/bench_registration.sh --all "$work/registration"
  echo "measured: $(measured_line)"
  echo
  if ! have_data; then echo "skipped: $data not available"; return; fi
  scripts/bench_registration.sh --all "$work/registration" | md_lines
}

section_registration-alone() {
  cmd "$build/tests/bench/bench_registration" --data "$data"
  echo "measured: $(measured_line)"
  echo
  if ! have_data; then echo "skipped: $data not available"; return; fi
  "$build/tests/bench/bench_registration" --data "$data" | md_lines
}

section_robust() {
  cmd scripts/bench_robust.sh "$work/robust"
  echo "measured: $(measured_line)"
  echo
  # The synthetic sequences need no data; the recordings are left out without it.
  scripts/bench_robust.sh "$work/robust" | md_lines
}

section_objects() {
  cmd scripts/bench_objects.sh "$work/objects"
  echo "measured: $(measured_line)"
  echo
  scripts/bench_objects.sh "$work/objects" | md_lines
}

section_instances() {
  cmd scripts/bench_instances.sh "$work/instances"
  echo "measured: $(measured_line)"
  echo
  scripts/bench_instances.sh "$work/instances" | md_lines
}

section_noise-merge() {
  cmd scripts/bench_noise_merge.sh "$work/noise-merge"
  echo "measured: $(measured_line)"
  echo
  scripts/bench_noise_merge.sh "$work/noise-merge" | md_lines
}

section_voxel-samples() {
  cmd scripts/bench_voxel_samples.sh "$work/voxel-samples"
  echo "measured: $(measured_line)"
  echo
  scripts/bench_voxel_samples.sh "$work/voxel-samples" | md_lines
}

section_run() {
  local w=$work/run
  if [ -n "${REPS:-}" ]; then echo "command: \`REPS=$REPS scripts/bench_run.sh $w\`  "; else cmd scripts/bench_run.sh "$w"; fi
  echo "measured: $(measured_line)"
  echo
  scripts/bench_run.sh "$w" 2> "$w.log"
}

section_batch() {
  cmd scripts/bench_batch.sh "$work/batch" 3
  echo "measured: $(measured_line)"
  echo
  scripts/bench_batch.sh "$work/batch" 3 | md_lines
}

# exp_section NAME: an experiment script's command, its table and where its CSV and plot are.
exp_section() {
  local name=$1 w=$work/exp-$1
  cmd scripts/exp_$name.sh "$w"
  echo "measured: $(measured_line)"
  echo
  scripts/exp_$name.sh "$w" 2> "$w.log" | md_lines
  echo
  grep '^# ' "$w.log" | grep -v '^# wrote' | sed 's/^# /- /' || true
  echo "- CSV and plot: \`$w/$name.csv\`, \`$w/$name.png\`"
}
section_exp-hysteresis() { exp_section hysteresis; }
section_exp-methods() { exp_section methods; }
section_exp-registration() { exp_section registration; }

section_write() {
  cmd "$build/tests/bench/bench_cloud_write" --points 5000000 --reps 5 --dir "$work/write"
  echo "measured: $(measured_line)"
  echo
  "$build/tests/bench/bench_cloud_write" --points 5000000 --reps 5 --dir "$work/write" | fenced
}

section_map() {
  local w=$work/map
  cmd scripts/bench_map.sh "$w"
  echo "measured: $(measured_line)"
  echo
  local table
  table=$(scripts/bench_map.sh "$w")
  echo "| --noise-merge | frames | voxels | frames/s | back-projection + integration [ms/frame] | peak RSS [MB] |"
  echo "|---|---|---|---|---|---|"
  # voxels in groups of three digits: 4917039 -> 4 917 039
  awk 'function group(n,  out) { while (length(n) > 3) { out = " " substr(n, length(n) - 2) out; n = substr(n, 1, length(n) - 3) }; return n out }
       NR > 1 { printf "| %s | %s | %s | %s | %s | %s |\n", $1, $2, group($3), $4, $5, $6 }' <<< "$table"
  echo
  echo "<details><summary>bench_map's output for each length</summary>"
  echo
  local n
  for merge in 0 2; do for n in 63 250 500 1000; do cat "$w/bench_spin$n-merge$merge.txt"; echo; done; done | fenced
  echo
  echo "</details>"
}

section_integrate() {
  local seq=$work/integrate/spin-office
  [ -d "$seq" ] || "$semap" synth "$seq" --trajectory spin --frames 63 > /dev/null 2>&1
  cmd "$build/tests/bench/bench_integrate" "$seq" --reps 5
  echo "measured: $(measured_line)"
  echo
  "$build/tests/bench/bench_integrate" "$seq" --reps 5 2> /dev/null | fenced
}

section_influence() {
  cmd "$build/tests/bench/bench_influence" --reps 5
  echo "measured: $(measured_line)"
  echo
  "$build/tests/bench/bench_influence" --reps 5 | fenced
}

section_network() {
  cmd "$build/tests/bench/bench_network" --models ../shared/models --data "$data" --reps 5 --semap "$semap"
  echo "measured: $(measured_line)"
  echo
  if ! have_data || [ ! -d ../shared/models ]; then echo "skipped: $data or ../shared/models not available"; return; fi
  "$build/tests/bench/bench_network" --models ../shared/models --data "$data" --reps 5 --semap "$semap" \
    --work "$work/network" | fenced
}

section_grid() {
  cmd "$build/tests/semap_tests" "--gtest_filter='Grid.*'"
  echo "measured: $(measured_line)"
  echo
  local out passed
  out=$("$build/tests/semap_tests" --gtest_filter='Grid.*')
  passed=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) tests\{0,1\}\..*/\1/p' <<< "$out")
  echo "All ${passed:-?} grid tests pass, among them these literal expectations:"
  echo
  cat <<'EOF'
The filled midpoint circle (Appendix A) is computed in one quadrant and
mirrored without duplicates. Compared with brute-force enumeration of
dx²+dy² ≤ r² for r = 0..64, the paper's variant never misses a cell but adds
the cells with r² < dx²+dy² < (r+½)² (4 at r = 1, 8 at r = 2, 6860 over r =
0..64); semap offers both and uses the exact disk. The 2D beam walk visits
every cell the beam crosses (a supercover walk, diagonal steps through exact
corners, the same cells backwards when reversed); the paper's fixed-step
formula is implemented too, and a test shows it skipping and repeating cells.
EOF
}

# --- the report file ------------------------------------------------------------
skeleton() {
  cat <<'EOF'
# semap benchmark report

<!-- begin header: scripts/bench_report.sh rewrites this block when it runs every section -->
<!-- end header -->

Written by `scripts/bench_report.sh`: each block is the output of one
benchmark with the command that produced it.

## Semantic accuracy: posts vs hysteresis

<!-- begin accuracy: scripts/bench_report.sh rewrites this block -->
<!-- end accuracy -->

## Registration

### Whole runs with ICP poses

<!-- begin registration: scripts/bench_report.sh rewrites this block -->
<!-- end registration -->

### Every method over the full sequences

<!-- begin registration-all: scripts/bench_report.sh rewrites this block -->
<!-- end registration-all -->

### Registration alone

<!-- begin registration-alone: scripts/bench_report.sh rewrites this block -->
<!-- end registration-alone -->

### Robust registration: features, colour, loop closure

<!-- begin robust: scripts/bench_report.sh rewrites this block -->
<!-- end robust -->

## Objects: label refinement by segments, instances

<!-- begin objects: scripts/bench_report.sh rewrites this block -->
<!-- end objects -->

### Instances: posts near each other, pieces the same boxes reached

<!-- begin instances: scripts/bench_report.sh rewrites this block -->
<!-- end instances -->

## Depth samples a labeled voxel needs

<!-- begin voxel-samples: scripts/bench_report.sh rewrites this block -->
<!-- end voxel-samples -->

## Noisy depth joining the surface seen before

<!-- begin noise-merge: scripts/bench_report.sh rewrites this block -->
<!-- end noise-merge -->

## The whole command

<!-- begin run: scripts/bench_report.sh rewrites this block -->
<!-- end run -->

## Point-cloud files

<!-- begin write: scripts/bench_report.sh rewrites this block -->
<!-- end write -->

## Mapping throughput and memory

<!-- begin map: scripts/bench_report.sh rewrites this block -->
<!-- end map -->

## Post index and labeling

<!-- begin influence: scripts/bench_report.sh rewrites this block -->
<!-- end influence -->

## Networks run by semap

<!-- begin network: scripts/bench_report.sh rewrites this block -->
<!-- end network -->

## 2D grid kernels

<!-- begin grid: scripts/bench_report.sh rewrites this block -->
<!-- end grid -->

## Batch runs

<!-- begin batch: scripts/bench_report.sh rewrites this block -->
<!-- end batch -->

## Experiments

<!-- begin exp-hysteresis: scripts/bench_report.sh rewrites this block -->
<!-- end exp-hysteresis -->

<!-- begin exp-methods: scripts/bench_report.sh rewrites this block -->
<!-- end exp-methods -->

<!-- begin exp-registration: scripts/bench_report.sh rewrites this block -->
<!-- end exp-registration -->
EOF
}

# splice NAME FILE: the block NAME of the report becomes FILE's lines.
splice() {
  local name=$1 body=$2 tmp="$report.tmp.$$"
  if ! grep -q "^<!-- begin $name:" "$report" || ! grep -qx "<!-- end $name -->" "$report"; then
    echo "bench_report.sh: $report has no block '$name' (<!-- begin $name: ... --> ... <!-- end $name -->)" >&2
    return 1
  fi
  awk -v name="$name" -v body="$body" '
    index($0, "<!-- begin " name ":") == 1 { print; while ((getline line < body) > 0) print line; skip = 1; next }
    $0 == "<!-- end " name " -->" { skip = 0 }
    !skip { print }' "$report" > "$tmp"
  mv "$tmp" "$report"
}

[ -f "$report" ] || skeleton > "$report"

failed=()
for s in "${ordered[@]}"; do
  body="$work/report/$s.md" log="$work/report/$s.log"
  echo "bench_report.sh: $s (log: $log)" >&2
  start=$SECONDS
  # In the background so that set -e holds inside the section (it does not
  # in the condition of an if).
  ( "section_$s" ) > "$body.new" 2> "$log" &
  if wait $!; then
    mv "$body.new" "$body"
    splice "$s" "$body"
    echo "bench_report.sh: $s done in $((SECONDS - start)) s" >&2
  else
    echo "bench_report.sh: $s failed after $((SECONDS - start)) s, its block is unchanged; the end of $log:" >&2
    tail -5 "$log" >&2
    failed+=("$s")
  fi
done

if [ $every = 1 ] && [ ${#failed[@]} = 0 ]; then
  header_line > "$work/report/header.md"
  splice header "$work/report/header.md"
fi
if [ ${#failed[@]} -gt 0 ]; then
  echo "bench_report.sh: failed: ${failed[*]}" >&2
  exit 1
fi
echo "bench_report.sh: wrote $report" >&2
