#!/usr/bin/env bash
# Is a run of the scaling sweep reproducible within its own intervals
# (issue 14)? Runs the sweep a second time with the same binary into
# RESULTS/rerun/scaling/ (--force: nothing reused), then compares it with
# RESULTS/scaling/, configuration by configuration (is each median inside
# the other run's interval?) and fit by fit (do the exponents' 95% intervals
# overlap?). Both runs should come from the same commit on a quiet machine.
#
#   experiments/reproducibility.sh RESULTS BUILD     (make reproducibility)
#
# Writes RESULTS/reproducibility/summary.csv (one row per configuration),
# summary_exponents.csv (one row per fitted series) and counts.txt.
set -euo pipefail
results=$1
bin=$2/radfmm
here=$(cd "$(dirname "$0")" && pwd)
first=$results/scaling/summary.csv
[ -f "$first" ] || { echo "reproducibility: $first is missing: run make experiments first" >&2; exit 2; }
"$bin" run "$here/scaling.json" --results "$results/rerun" --force
second=$results/rerun/scaling/summary.csv
out=$results/reproducibility
mkdir -p "$out"
commits=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "commit") c = i; next } $c != "" { print $c }' "$first" "$second" | sort -u)
if [ "$(echo "$commits" | wc -l)" -ne 1 ]; then
  echo "reproducibility: warning: the two runs come from different commits:" $commits >&2
fi
"$bin" fit-exponents "$first" --csv "$out/exponents_first.csv"
"$bin" fit-exponents "$second" --csv "$out/exponents_second.csv"
awk -f "$here/report/csv.awk" -f "$here/report/compare_runs.awk" "$first" "$second" \
  > "$out/summary.csv" 2> "$out/counts.txt"
awk -f "$here/report/csv.awk" -f "$here/report/compare_fits.awk" \
  "$out/exponents_first.csv" "$out/exponents_second.csv" > "$out/summary_exponents.csv" 2>> "$out/counts.txt"
rm -f "$out/exponents_first.csv" "$out/exponents_second.csv"
cat "$out/counts.txt"
