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
for e in scaling ablation tradeoff threads converged; do
  [ -s "$results/$e/summary.csv" ] || { echo "build.sh: no $results/$e/summary.csv (run the experiments first)" >&2; exit 1; }
done
rm -rf "$gen" "$fig"
mkdir -p "$gen" "$fig"

step() { echo "report: $*"; }

step "timing exponents"
"$bin" fit-exponents "$results/scaling/summary.csv" --csv "$results/scaling/exponents.csv" \
  --tex "$gen/exponents.tex" > /dev/null
# The methods by the names the rest of the report uses
sed -i 's/^\([^&]*\)& pre-fmm-s &/\1\& pre-FMM S \&/; s/^\([^&]*\)& pre-fmm-r &/\1\& pre-FMM R \&/;
        s/^\([^&]*\)& slfmm &/\1\& SLFMM \&/' "$gen/exponents.tex"

step "plot data, tables, numbers"
"$here/data.sh" "$results" "$gen"
"$here/tables.sh" "$results" "$gen"
"$here/numbers.sh" "$results" "$gen" "$mode" "$build"

# The seed's Figures 1-8, rendered from solves run there (radfmm render)
step "renderings (figures 1-8)"
"$here/figures.sh" "$mode" "$build" "$gen" "$fig"

step "figures"
plot() { gnuplot -e "gen='$gen'; out='$fig/$1.pdf'; scene='$2'; ${3:-}" "$plots/$4.gp"; }
for s in a b; do
  plot "time-$s" "$s" "col=2" time
  plot "setup-$s" "$s" "col=3" time
  plot "maxerr-$s" "$s" "col=2" error
  plot "meanerr-$s" "$s" "col=3" error
  plot "tradeoff-$s" "$s" "" tradeoff
done

step "LaTeX (paper/report.tex)"
if ! latexmk -pdf -interaction=nonstopmode -halt-on-error -cd paper/report.tex > "$gen/latexmk.log" 2>&1; then
  grep -A5 '^!' paper/report.log >&2 || tail -30 "$gen/latexmk.log" >&2
  echo "build.sh: LaTeX failed; the log is paper/report.log" >&2
  exit 1
fi
pages=$(grep -o 'Output written on [^(]*([0-9]* page' paper/report.log | grep -o '([0-9]*' | tr -d '(')
echo "report: paper/report.pdf, ${pages:-?} pages"
