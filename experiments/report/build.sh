#!/usr/bin/env bash
# From the experiments' summaries to paper/report.pdf (the second half of
# `make experiments`, after the runs): timing exponents, the plots' data,
# tables, numbers, figures, then LaTeX.
#
#   experiments/report/build.sh RESULTS MODE BUILD
#
# RESULTS: results (full) or results/quick (QUICK=1); MODE: full or quick;
# BUILD: the build folder holding radfmm. Writes paper/generated/ (tables,
# numbers.tex, the plots' data), paper/figures/ (PDF plots, PNG renderings)
# and paper/report.pdf. Run from the repository root.
set -euo pipefail
results=$1
mode=$2
build=$3
bin=$build/radfmm
here=experiments/report
plots=experiments/plots
gen=paper/generated
fig=paper/figures
[ -x "$bin" ] || { echo "build.sh: no $bin (make build)" >&2; exit 1; }
for e in scaling ablation tradeoff threads converged form_factor energy slow_convergence stability; do
  [ -s "$results/$e/summary.csv" ] || { echo "build.sh: no $results/$e/summary.csv (run the experiments first)" >&2; exit 1; }
done
rm -rf "$gen" "$fig"
mkdir -p "$gen" "$fig"

step() { echo "report: $*"; }

step "timing exponents"
"$bin" fit-exponents "$results/scaling/summary.csv" --csv "$results/scaling/exponents.csv" \
  --local "$results/scaling/local-exponents.csv" --tex "$gen/exponents.tex" > /dev/null
# The methods by the names the rest of the report uses
sed -i 's/^\([^&]*\)& pre-fmm-s &/\1\& pre-FMM S \&/; s/^\([^&]*\)& pre-fmm-r &/\1\& pre-FMM R \&/;
        s/^\([^&]*\)& slfmm &/\1\& SLFMM \&/; s/^\([^&]*\)& mlfmm &/\1\& MLFMM \&/' "$gen/exponents.tex"

step "plot data, tables, numbers"
"$here/data.sh" "$results" "$gen"
"$here/tables.sh" "$results" "$gen"
# experiments/closed_forms.sh writes its own two tables (issue 15)
cp "$results/closed_forms/closed-forms-table.tex" "$results/closed_forms/near-tol-cost-table.tex" "$gen/"
# experiments/visibility.sh writes its table (issue 12); results from before it have none
if [ -f "$results/visibility/visibility-table.tex" ]; then
  cp "$results/visibility/visibility-table.tex" "$gen/"
else
  printf '%s\n' '\begin{tabular}{l}\toprule not measured: these results predate experiments/visibility.sh \\\bottomrule\end{tabular}' > "$gen/visibility-table.tex"
fi
# experiments/distributed.sh's runs: the cost model of "Beyond one machine"
# (issue 13); results from before it have none
if [ -s "$results/distributed/summary.csv" ]; then
  awk -v OUT_TABLE="$gen/distributed-table.tex" -v OUT_NUMBERS="$gen/distributed-numbers.tex" \
    -f "$here/csv.awk" -f "$here/distributed_model.awk" "$results/distributed/summary.csv"
else
  printf '%s\n' '\newcommand{\DistMeasured}{0}' > "$gen/distributed-numbers.tex"
fi
"$here/numbers.sh" "$results" "$gen" "$mode" "$build"
# experiments/visibility_samples.sh's rays-per-pair runs (issue 12): their
# table and the sentences judging the default k (results from before it have
# none: the table says so and the text leaves them out)
samples_csv=$results/visibility/summary-samples.csv
[ -s "$samples_csv" ] || samples_csv=/dev/null
awk -v numbers="$gen/visibility-samples-numbers.tex.tmp" -f "$here/csv.awk" -f "$here/visibility_samples.awk" \
  "$samples_csv" $([ -s "$results/visibility/summary.csv" ] && echo "$results/visibility/summary.csv") \
  > "$gen/visibility-samples-table.tex.tmp"
mv "$gen/visibility-samples-numbers.tex.tmp" "$gen/visibility-samples-numbers.tex"
mv "$gen/visibility-samples-table.tex.tmp" "$gen/visibility-samples-table.tex"

# The seed's Figures 1-8, rendered from solves run there (radfmm render)
step "renderings (figures 1-8)"
"$here/figures.sh" "$mode" "$build" "$gen" "$fig"
# Scene C without and with visibility, and a box method's error with it
step "renderings (visibility)"
"$here/visibility_figures.sh" "$mode" "$build" "$gen" "$fig"

# Row sums of scene B's operator per form factor, sorted (energy.sh's raw
# CSVs). The raw CSVs are not in git: from committed summaries alone, the
# row sums (geometry only, deterministic) are recomputed by the same
# `radfmm furnace` command at the summary's N.
step "row sums"
for ff in point polygon; do
  raw=$(ls "$results"/energy/raw/furnace-b-*-"$ff"-4.csv 2> /dev/null | head -1 || true)
  if [ ! -s "$raw" ]; then
    n_energy=$([ "$mode" = quick ] && echo 3000 || echo 20000)
    raw=$gen/data/furnace-b-$ff.csv
    echo "report: no raw row sums in $results/energy/raw (not kept in git): radfmm furnace on B, N = $n_energy, $ff"
    # (the threshold only with the polygon rule: furnace refuses it with point)
    "$bin" furnace -q --scene scenes/b.json --n "$n_energy" --form-factor "$ff" \
      $([ "$ff" = polygon ] && echo --polygon-threshold 4) \
      --out "$raw" --json "${raw%.csv}.json" > /dev/null
  fi
  echo '{ print v("row_sum") }' | awk -f "$here/csv.awk" -f /dev/stdin "$raw" | sort -g -r |
    awk '{ v[NR] = $1 } END { for (i = 1; i <= NR; i++) print (i - 0.5) / NR, v[i] }' \
    > "$gen/data/rowsums-b-$ff.dat"
done

# The fit-cutoff sweep (stability.sh); a zero cutoff sits at 1e-16 on the log axis
step "cutoff sweep"
for m in pre-fmm-s pre-fmm-r slfmm; do
  echo 'v("group") == "cutoff" && v("method") == M && v("outcome") == "ok" { c = v("value") + 0; print (c > 0 ? c : 1e-16), v("max_abs") }' |
    awk -v M="$m" -f "$here/csv.awk" -f /dev/stdin "$results/stability/summary.csv" > "$gen/data/cutoff-$m.dat"
done

# make bench's history across commits (results/bench/history.csv, whichever
# mode: benchmarks are not part of the experiments); no figure without it
step "benchmark history"
if [ -s results/bench/history.csv ]; then
  awk -v out="$gen/data" -f "$here/csv.awk" -f "$here/bench_history.awk" results/bench/history.csv
fi

# The direct method's time per iteration at the trade-off's N, per scene,
# for the trade-off figure's reference line: the trade-off's own direct
# runs if it has them, else the scaling run at the same scene and N.
for s in a b; do
  awk -v S="$s" -f "$here/csv.awk" -f "$here/direct_time.awk" \
    "$results/tradeoff/summary.csv" "$results/scaling/summary.csv" > "$gen/data/direct-trade-$s.dat"
done

step "figures"
plot() { gnuplot -e "gen='$gen'; out='$fig/$1.pdf'; scene='$2'; ${3:-}" "$plots/$4.gp"; }
for s in a b; do
  plot "time-$s" "$s" "col=2" time
  plot "time7-$s" "$s" "col=2; series='7'" time
  plot "local-$s" "$s" "" local_exponent
  plot "setup-$s" "$s" "col=3" time
  plot "maxerr-$s" "$s" "col=2" error
  plot "meanerr-$s" "$s" "col=3" error
  plot "tradeoff-$s" "$s" "" tradeoff
done
plot "rowsums-b" "b" "" rowsums
default_cutoff=$("$bin" solve --help | sed -n 's/.*--fit-cutoff FLOAT=\([^ ]*\).*/\1/p')
plot "cutoff" "a" "default_cutoff=${default_cutoff:-1e-6}" cutoff
rm -f "$fig/bench-history.pdf"  # never a stale one: the report includes it if present
if [ -s "$gen/data/bench-history.gp" ]; then plot "bench-history" "a" "" bench_history; fi

step "LaTeX (paper/report.tex)"
# max_print_line: TeX's log lines unwrapped, for the layout check below
if ! max_print_line=10000 latexmk -pdf -interaction=nonstopmode -halt-on-error -cd paper/report.tex \
    > "$gen/latexmk.log" 2>&1; then
  grep -A5 '^!' paper/report.log >&2 || tail -30 "$gen/latexmk.log" >&2
  echo "build.sh: LaTeX failed; the log is paper/report.log" >&2
  exit 1
fi
pages=$(grep -o 'Output written on [^(]*([0-9]* page' paper/report.log | grep -o '([0-9]*' | tr -d '(')
# The layout check: any box more than 1pt too wide or too high, or a float
# too large for its page, fails the build, each named with its page
# (layout_check.awk; the PDF stays, to look at).
if ! awk -f "$here/layout_check.awk" paper/report.log >&2; then
  echo "build.sh: the report does not fit its pages (above; paper/report.pdf, paper/report.log)" >&2
  exit 1
fi
echo "report: paper/report.pdf, ${pages:-?} pages, no overfull box or float"
