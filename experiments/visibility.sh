#!/usr/bin/env bash
# Visibility (issue 12, part 8, in part): what --visibility auto decides on
# scenes A, B, C and D and what that costs, and every box method and mlfmm
# (per pair, and with --visibility-grain block: rows "rays-block") with
# --visibility rays against the direct method with the same rays on the two
# scenes where occlusion matters (C, the Cornell box with its blocks; D, a
# room divided by a wall with a doorway): the far field's classes, the rays,
# the setup and one apply against the same method without visibility, and
# the error after 3 Jacobi iterations. Then experiments/visibility_samples.sh:
# the rays per pair, k, against a many-ray reference (its summary-samples.csv
# beside this one's summary).
#
#   experiments/visibility.sh RESULTS MODE BUILD
#
# Writes RESULTS/visibility/summary.csv (one row per scene, method and
# visibility mode) and the report's table RESULTS/visibility/
# visibility-table.tex (experiments/report/build.sh copies it), and
# summary-samples.csv; per-patch results in RESULTS/visibility/raw/ (not in
# git). Sizes are small (N = 5,000 in full mode): the direct method with rays
# casts k = 16 segments for every facing pair the audit cannot clear, 1.3e8
# rays on C at N = 5,000.
# TABLE_ONLY=1 rewrites the table from an existing summary.csv.
set -euo pipefail
results=$1
mode=$2
bin=$3/radfmm
out=$results/visibility
samples=16  # --visibility-samples, passed explicitly: the report's caption quotes it
n=$([ "$mode" = quick ] && echo 1500 || echo 5000)
json() { jq -r "$1" "$2"; }
load() { cut -d' ' -f1 /proc/loadavg; }

# solve SCENE METHOD VISIBILITY: one 3-iteration solve into $runs/raw/
solve() {
  local name=$runs/raw/$1-$2-$3
  echo "visibility: $1 N=$n $2 --visibility $3"
  local k=() v=$3
  [ "$3" = none ] || k=(--visibility-samples "$samples")
  # rays-block: rays with one sampled correction per receiver and leaf block (mlfmm)
  [ "$3" = rays-block ] && v=rays && k+=(--visibility-grain block)
  # mlfmm without rays sums the band as it does with them (methods/band_model.hpp),
  # so that its apply is the baseline of their overhead
  [ "$2" = mlfmm ] && [ "$3" = none ] && k+=(--band sum)
  "$bin" solve -q --scene "scenes/$1.json" --n "$n" --method "$2" --visibility "$v" "${k[@]}" \
    --iterations 3 --out "$name.csv" --metrics "$name.json"
}

# row SCENE METHOD VISIBILITY REFERENCE_VISIBILITY: a summary row, its error
# against direct with REFERENCE_VISIBILITY ("" for none)
row() {
  local s=$1 m=$2 v=$3 ref=$4 j=$runs/raw/$1-$2-$3.json
  local errors="," compared=$runs/raw/compare-$1-$2-$3.json
  if [ -n "$ref" ]; then
    "$bin" compare "$runs/raw/$s-$m-$v.csv" "$runs/raw/$s-direct-$ref.csv" --json "$compared" > /dev/null
    errors=$(json '[.all.max_abs, .all.mean_abs] | map(tostring) | join(",")' "$compared")
  fi
  # One read of the run's metrics: N, what it decided, every segment traced
  # (near and far: the far field's are in .visibility.rays), setup, the
  # median apply, the far field's classes
  local median='.apply_seconds | sort | .[(length / 2 | floor)]'
  local fields
  fields=$(json "[.n, (.visibility.decision // \"none\"), (.visibility.rays // 0), (.visibility.seconds // \"\"),
      .setup_seconds, ($median)] + (.visibility.far_field // {} | [.interactions, .culled, .visible_by_rays, .hidden, .partial])
      | map(. // \"\" | tostring) | join(\",\")" "$j")
  local without prov
  without=$(json "$median" "$runs/raw/$s-$m-none.json")
  prov=$(json '[.provenance.git_commit, (.provenance.git_dirty|tostring), .provenance.date]|join(",")' "$j")
  # fields: n .. apply_s, then the far classes; apply_without_s goes between
  local head=${fields%%,*} rest=${fields#*,}
  IFS=, read -r decision rays seconds setup apply far <<< "$rest"
  echo "$s,$head,$m,$v,$decision,$rays,$seconds,$setup,$apply,$without,$far,${ref:+direct $ref},$errors,$(load),$prov" >> "$summary"
}

# Every run, into a new folder that replaces the old one only when all have run
measure() {
  runs=$results/visibility.new
  rm -rf "$runs"
  mkdir -p "$runs/raw"
  summary=$runs/summary.csv.tmp
  echo "scene,n,method,visibility,decision,rays,visibility_s,setup_s,apply_s,apply_without_s,far_pairs,culled,visible_by_rays,hidden,partial,reference,max_abs,mean_abs,load,commit,dirty,date" > "$summary"
  # auto against none, direct: A and B need no rays if the audit proves it
  local s m
  for s in a b c d; do
    solve "$s" direct none
    solve "$s" direct auto
    row "$s" direct none ""
    row "$s" direct auto none
  done
  # Rays in every box method and mlfmm, against direct with rays, on C and D
  for s in c d; do
    solve "$s" direct rays
    row "$s" direct rays none
    for m in pre-fmm-s pre-fmm-r slfmm; do
      solve "$s" "$m" none
      solve "$s" "$m" rays
      row "$s" "$m" none none
      row "$s" "$m" rays rays
    done
    # mlfmm per pair, and by leaf blocks (--visibility-grain block)
    solve "$s" mlfmm none
    row "$s" mlfmm none none
    for v in rays rays-block; do
      solve "$s" mlfmm "$v"
      row "$s" mlfmm "$v" rays
    done
  done
  mv "$summary" "$runs/summary.csv"
  bash experiments/visibility_samples.sh "$runs" "$mode" "$(dirname "$bin")"
  rm -rf "$out"
  mv "$runs" "$out"
}

if [ "${TABLE_ONLY:-}" = 1 ]; then
  [ -f "$out/summary.csv" ] || { echo "visibility.sh: TABLE_ONLY=1 needs $out/summary.csv" >&2; exit 1; }
else
  measure
fi

# The report's table: one row per (scene, method, visibility) of interest
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  function tex(s) { gsub(/_/, "\\_", s); return s }
  function num(x, f) { return x == "" ? "--" : sprintf(f, x) }
  BEGIN { print "% Generated by experiments/visibility.sh; do not edit."
          print "\\begin{tabular}{lllrrrrrl}\\toprule"
          print "scene, N & method & visibility & rays/patch & setup s & apply ratio & partial far & max abs & against \\\\\\midrule" }
  $c["visibility"] != "none" {
    far = $c["far_pairs"] == "" || $c["far_pairs"] == 0 ? "--" : sprintf("%d of %d", $c["partial"], $c["far_pairs"])
    ratio = $c["apply_without_s"] > 0 ? sprintf("%.2f", $c["apply_s"] / $c["apply_without_s"]) : "--"
    printf "%s, %d & %s & %s (%s) & %s & %.2f & %s & %s & %s & %s \\\\\n", toupper($c["scene"]), $c["n"], tex($c["method"]),
      $c["visibility"], $c["decision"], num($c["rays"] / $c["n"], "%.0f"), $c["setup_s"], ratio, far,
      num($c["max_abs"], "%.1e"), $c["reference"] == "" ? "--" : $c["reference"] }
  END { print "\\bottomrule\\end{tabular}" }' "$out/summary.csv" > "$out/visibility-table.tex.tmp"
mv "$out/visibility-table.tex.tmp" "$out/visibility-table.tex"
echo "visibility: $out/summary.csv"
