# Shared by the experiment scripts (sourced from the repository's root): a
# manifest of runs with a parameter table beside it, one `semap batch` over
# it, and the experiment's CSV, Markdown table and PNG plot from its summary.
#
# exp_setup WORK_DIR           $work (created, absolute) and $semap (SEMAP_BUILD=DIR, default build)
# exp_begin NAME PARAM...      start $work/NAME.manifest and $work/NAME-params.csv (header: index,PARAM...)
# exp_add SEQ OUT 'VALUES' FLAGS...  one run: VALUES are the parameters' values, comma-separated
# exp_run NAME                 semap batch over the manifest -> $work/NAME-summary.csv (runs may fail: the
#                              table says so)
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
  (IFS=,; echo "index,$*") > "$work/$name-params.csv"
}

exp_add() {
  local seq=$1 out=$2 values=$3; shift 3
  exp_runs=$((exp_runs + 1))
  printf '%q %q' "$seq" "$out" >> "$work/$exp_name.manifest"
  printf ' %q' "$@" -q --no-plots >> "$work/$exp_name.manifest"
  echo >> "$work/$exp_name.manifest"
  echo "$exp_runs,$values" >> "$work/$exp_name-params.csv"
}

exp_run() {
  local name=$1
  echo "\$ semap batch $work/$name.manifest -j ${jobs:-2} --summary $work/$name-summary.csv   # $exp_runs runs" >&2
  local start=$SECONDS
  $semap batch "$work/$name.manifest" -j "${jobs:-2}" -q --summary "$work/$name-summary.csv" > /dev/null ||
    echo "# some runs failed: see the status and error columns" >&2
  echo "# $exp_runs runs in $((SECONDS - start)) s" >&2
}

exp_table() {
  local name=$1 base=$2; shift 2
  python3 - "$work/$name-params.csv" "$work/$name-summary.csv" "$base" "$@" <<'PY'
import csv, sys
params_path, summary_path, base, wanted = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
params = list(csv.DictReader(open(params_path)))
summary = {r["index"]: r for r in csv.DictReader(open(summary_path))}
header = list(next(csv.reader(open(summary_path))))
columns = []
for w in wanted:
    columns += [c for c in header if c.startswith("iou_")] if w == "iou_*" else [w]
names = [c for c in params[0].keys() if c != "index"] if params else []
rows = []
for p in params:
    s = summary.get(p["index"], {})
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
