#!/usr/bin/env bash
# Is a run of the scaling sweep reproducible within its own intervals
# (issue 14)? Runs the sweep a second time with the same binary into
# RESULTS/rerun/scaling/ (--force: nothing reused), then compares it with
# RESULTS/scaling/, configuration by configuration (is each median inside
# the other run's interval?) and fit by fit (do the exponents' 95% intervals
# overlap?). Both runs should come from the same commit on a quiet machine.
#
#   experiments/reproducibility.sh RESULTS BUILD     (make reproducibility)
#   COMPARE_ONLY=1 experiments/reproducibility.sh RESULTS BUILD   (compare again)
#
# Writes RESULTS/reproducibility/summary.csv (one row per configuration),
# summary_exponents.csv (one row per fitted series), counts.txt and
# commit.txt (the first run's commit: the report shows the comparison only
# while results/scaling is still that run). Nothing is left half-written: the
# folder is emptied first and its files moved into place at the end.
set -euo pipefail
results=$1
bin=$2/radfmm
here=$(cd "$(dirname "$0")" && pwd)
first=$results/scaling/summary.csv
[ -f "$first" ] || { echo "reproducibility: $first is missing: run make experiments first" >&2; exit 2; }
# COMPARE_ONLY=1: compare the runs already there (no rerun)
# The rerun's intervals are floored by the same earlier comparison as the
# first run's (make experiments), read before this one replaces it
drift=()
[ -f "$results/reproducibility/summary.csv" ] && drift=(--drift "$results/reproducibility/summary.csv")
[ "${COMPARE_ONLY:-}" = 1 ] || "$bin" run "$here/scaling.json" --results "$results/rerun" --force "${drift[@]}"
second=$results/rerun/scaling/summary.csv
out=$results/reproducibility
rm -rf "$out"
mkdir -p "$out/tmp"
commits=$(awk -F, 'FNR == 1 { for (i = 1; i <= NF; i++) if ($i == "commit") c = i; next } $c != "" { print $c }' "$first" "$second" | sort -u)
if [ "$(echo "$commits" | wc -l)" -ne 1 ]; then
  echo "reproducibility: warning: the two runs come from different commits:" $commits >&2
fi
t=$out/tmp
failed() { cat "$t/counts.txt" >&2; echo "reproducibility: comparison failed" >&2; exit 2; }
"$bin" fit-exponents "$first" --csv "$t/exponents_first.csv"
"$bin" fit-exponents "$second" --csv "$t/exponents_second.csv"
awk -f "$here/report/csv.awk" -f "$here/report/compare_runs.awk" "$first" "$second" \
  > "$t/summary.csv" 2> "$t/counts.txt" || failed
awk -f "$here/report/csv.awk" -f "$here/report/compare_fits.awk" \
  "$t/exponents_first.csv" "$t/exponents_second.csv" > "$t/summary_exponents.csv" 2>> "$t/counts.txt" || failed
echo "$commits" | head -1 > "$t/commit.txt"
mv "$t/summary.csv" "$t/summary_exponents.csv" "$t/counts.txt" "$t/commit.txt" "$out/"
rm -rf "$t"
cat "$out/counts.txt"
