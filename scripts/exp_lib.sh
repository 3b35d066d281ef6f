# Shared by the experiment scripts (sourced from the repository's root): a
# manifest of runs with a parameter table beside it, one `semap batch` over
# it, and the experiment's CSV, Markdown table and PNG plot from its summary.
#
# exp_setup WORK_DIR           $work (created, absolute) and $semap (SEMAP_BUILD=DIR, default build)
# exp_begin NAME PARAM...      start $work/NAME.manifest and $work/NAME-params.csv (header: output,PARAM...)
# exp_add SEQ OUT 'VALUES' FLAGS...  one run: VALUES are the parameters' values, comma-separated
# exp_run NAME                 semap batch over the manifest, EXP_CHUNK (default 12) lines at a time ->
#                              $work/NAME-summary-K.csv; each chunk's outputs are removed once its summary
#                              is written (a run writes 0.1 GB and more), unless KEEP_OUTPUTS=1. Runs may
#                              fail: the table says so.
# exp_table NAME OUT_BASE COLUMN...  OUT_BASE.csv and OUT_BASE.md: the parameters and these summary columns
#                              ("iou_*" = every per-class IoU column), one row per run
source "$(dirname "${BASH_SOURCE[0]}")/bench_lib.sh"

exp_setup() {
  semap=$(realpath "${SEMAP_BUILD:-build}/apps/semap")
  mkdir -p "$1"
  work=$(cd "$1" && pwd)
}

exp_runs=0
exp_begin() {
  local name=$1; shift
  exp_name=$name exp_runs=0
  : > "$work/$name.manifest"
  rm -f "$work/$name"-summary-*.csv "$work/$name"-summary-*.csv.md "$work/$name"-chunk-*.manifest
  (IFS=,; echo "output,$*") > "$work/$name-params.csv"
}

exp_add() {
  local seq=$1 out=$2 values=$3; shift 3
  exp_runs=$((exp_runs + 1))
  printf '%q %q' "$seq" "$out" >> "$work/$exp_name.manifest"
  printf ' %q' "$@" -q --no-plots >> "$work/$exp_name.manifest"
  echo >> "$work/$exp_name.manifest"
  echo "$out,$values" >> "$work/$exp_name-params.csv"
}

exp_run() {
  local name=$1 chunk=${EXP_CHUNK:-12} start=$SECONDS k=0 failed=0
  echo "\$ semap batch $work/$name-chunk-K.manifest -j ${JOBS:-2} --summary $work/$name-summary-K.csv   # $exp_runs runs, $chunk per chunk" >&2
  split -l "$chunk" -d -a 3 --additional-suffix=.manifest "$work/$name.manifest" "$work/$name-chunk-"
  for part in "$work/$name"-chunk-*.manifest; do
    k=${part%.manifest} k=${k##*-chunk-}
    $semap batch "$part" -j "${JOBS:-2}" -q --summary "$work/$name-summary-$k.csv" > /dev/null 2>> "$work/$name-errors.log" ||
      failed=1
    [ "${KEEP_OUTPUTS:-0}" = 1 ] || rm -rf "$work/out"
  done
  [ $failed = 0 ] || echo "# some runs failed: see the status and error columns ($work/$name-errors.log)" >&2
  echo "# $exp_runs runs in $((SECONDS - start)) s" >&2
}

exp_table() {
  local name=$1 base=$2; shift 2
  python3 - "$work/$name-params.csv" "$base" "$@" "$work/$name"-summary-*.csv <<'PY'
import csv, sys
params_path, base = sys.argv[1], sys.argv[2]
wanted = [a for a in sys.argv[3:] if not a.endswith(".csv")]
summaries = [a for a in sys.argv[3:] if a.endswith(".csv")]
params = list(csv.DictReader(open(params_path)))
summary, header = {}, []
for path in summaries:
    for r in csv.DictReader(open(path)):
        summary[r["output"]] = r
    header += [c for c in next(csv.reader(open(path))) if c not in header]
columns = []
for w in wanted:
    columns += [c for c in header if c.startswith("iou_")] if w == "iou_*" else [w]
names = [c for c in params[0].keys() if c != "output"] if params else []
rows = []
for p in params:
    s = summary.get(p["output"], {})
    rows.append([p[n] for n in names] + [s.get(c, "") for c in columns] +
                [s.get("status", "missing"), s.get("error", "")])
out = names + columns + ["status", "error"]
with open(base + ".csv", "w", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(out)
    w.writerows(rows)
with open(base + ".md", "w") as f:
    f.write("| " + " | ".join(out) + " |\n|" + "---|" * len(out) + "\n")
    for r in rows:
        f.write("| " + " | ".join(x.replace("|", "\\|") for x in r) + " |\n")
PY
}

# exp_plot PNG GNUPLOT_COMMANDS: a 900x500 PNG drawn by gnuplot (Debian's gnuplot-nox).
exp_plot() {
  local png=$1; shift
  command -v gnuplot > /dev/null || { echo "# no gnuplot (apt-get install gnuplot-nox): $png not drawn" >&2; return 0; }
  gnuplot -e "set terminal pngcairo size 900,500 noenhanced; set output '$png'; set datafile separator ','; $*"
}
