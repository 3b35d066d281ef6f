#!/usr/bin/env bash
# Builds semap with AddressSanitizer + UndefinedBehaviorSanitizer into
# build-sanitize/ and runs the whole test suite under them. Every finding is
# fatal, in the test binary and in every `semap` process it spawns.
# Needs the packages of scripts/install-deps.sh (CI runs scripts/test.sh first).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=build-sanitize

# float-cast-overflow is not part of GCC's -fsanitize=undefined; it is added so
# that a float -> int conversion out of range is a finding too.
# RelWithDebInfo (-O2 -g): file:line in every report; the whole suite runs in
# about 9 minutes so on 2 cores (every test, none excluded).
mkdir -p "$build"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSEMAP_SANITIZE=address,undefined,float-cast-overflow \
  -DSEMAP_BUILD_BENCH=OFF > "$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j"$(nproc)"

# ASan and LSan reports go to files, one per process (report.<pid>): the tests
# capture or discard the stderr of the `semap` processes they spawn, so a
# report there would be lost. Any report file fails this script, even from a
# process whose exit status a test ignores. UBSan reports go to stderr (GCC 12's
# UBSan in an ASan build ignores log_path). A report makes its process exit
# with 86 (ASan, LSan) or 87 (UBSan), codes semap never uses (0, 1, 2, 130,
# 143), so a test that checks the exit status of `semap` fails.
logs=$root/$build/sanitizer-logs
rm -rf "$logs"
mkdir -p "$logs"
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:exitcode=86:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:log_path=$logs/report"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=87"

status=0
(cd "$build" && ctest --output-on-failure -j"$(nproc)") || status=$?

reports=("$logs"/report.*)
if [ -e "${reports[0]}" ]; then
  for r in "${reports[@]}"; do
    echo "=== $r"
    cat "$r"
  done
  echo "test-sanitize: ${#reports[@]} sanitizer report(s) above" >&2
  exit 1
fi
exit "$status"
