#!/usr/bin/env bash
# The plots' data: whitespace-separated files under GENERATED/data, one per
# scene, method and kind of point, filtered from the experiments'
# summary.csv files by awk, so that gnuplot never has to tell measured,
# extrapolated and sampled rows apart itself.
#
#   experiments/report/data.sh RESULTS GENERATED
#
# From scaling/summary.csv (scaling_points.awk), exponents.csv and
# local-exponents.csv (radfmm fit-exponents; fit_lines.awk), for the cost
# model's K (and direct), and with a 7 after the kind for K = 7:
#   time-S-M.dat    N, median time per iteration, setup, its quartiles, K (measured runs)
#   extrap-S-M.dat  N, time per iteration extrapolated from direct's throughput, quartiles
#   err-S-M.dat     N, max abs, mean abs error, end to end against direct (3 iterations)
#   errs-S-M.dat    the same for one apply on sampled receivers (large N)
#   conv-S-M.dat    N, max abs, mean abs error, both solved to the converged tolerance
#   fit-S-M.dat     the fitted power line at both ends of its fit range
#   local-S-M.dat   N, local exponent between successive sizes, K at both
#   fits-S.gp       gnuplot arrays fitb[], fitci[], fitb7[], fitci7[] of the fitted exponents
# From tradeoff/summary.csv (trade_points.awk, pareto.awk):
#   trade-S-M.dat   max abs, time per iteration, P, K, radius, fit cutoff
#   front-S-M.dat   its Pareto front
set -euo pipefail
here=$(dirname "$0")
results=$1
out=$2/data
rm -rf "$out"
mkdir -p "$out"
lib=$here/csv.awk

awk -v out="$out" -f "$lib" -f "$here/scaling_points.awk" "$results/scaling/summary.csv"
awk -v out="$out" -f "$lib" -f "$here/fit_lines.awk" \
  "$results/scaling/exponents.csv" "$results/scaling/local-exponents.csv"
awk -v out="$out" -f "$lib" -f "$here/trade_points.awk" "$results/tradeoff/summary.csv"

# Sorted by N for lines; fronts from the points sorted by error, then time
for f in "$out"/time*-*.dat "$out"/extrap*-*.dat "$out"/err*-*.dat "$out"/conv*-*.dat \
  "$out"/local*-*.dat; do
  [ -e "$f" ] && sort -g -o "$f" "$f"
done
for f in "$out"/trade-*.dat; do
  [ -e "$f" ] || continue
  sort -g -k1,1 -k2,2 "$f" | awk -f "$here/pareto.awk" > "${f/trade-/front-}"
done
