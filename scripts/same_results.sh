#!/usr/bin/env bash
# Runs two semap binaries (e.g. a build of the last release and the current
# build) on the same inputs and checks that every output file is the same
# (scripts/compare_results.py): the check that a refactoring changed no result.
#   scripts/same_results.sh OLD_SEMAP NEW_SEMAP [WORK_DIR]
# Runs both methods and crop modes on data/sample, and ICP runs on the
# recordings of ../shared/data when it is there.
set -euo pipefail
cd "$(dirname "$0")/.."
old=$1; new=$2; work=${3:-/tmp/semap-same-results}
data=../shared/data
mkdir -p "$work"
runs=(
  "sample-hysteresis|data/sample --poses groundtruth"
  "sample-hysteresis-obb-always|data/sample --poses groundtruth --crop obb --crop-when always"
  "sample-posts|data/sample --method posts --poses groundtruth"
  "sample-posts-gaussian|data/sample --method posts --poses groundtruth --influence gaussian --beams 3"
)
if [ -d "$data" ]; then
  runs+=("redkitchen-hysteresis|$data/redkitchen --poses groundtruth"
         "redkitchen-posts-icp|$data/redkitchen --method posts"
         "icl-livingroom-icp|$data/icl-livingroom --stride 2"
         "princeton-box-icp|$data/princeton-box")
fi
status=0
for r in "${runs[@]}"; do
  name=${r%%|*}; args=${r#*|}
  for side in old new; do
    bin=$old; [ $side = new ] && bin=$new
    rm -rf "$work/$side-$name"
    # shellcheck disable=SC2086
    "$bin" map $args -q --out "$work/$side-$name" > /dev/null
  done
  python3 scripts/compare_results.py "$work/old-$name" "$work/new-$name" || status=1
done
exit $status
