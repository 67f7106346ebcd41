#!/usr/bin/env bash
# Both form factors on scene B (issue 4): the row-sum distribution of the
# operator on B, the furnace error in B closed (scenes/b_closed.json), and
# how much the point rule misestimates B's converged solution (direct
# method, --tol 1e-6, point against polygon).
#
#   experiments/energy.sh RESULTS MODE BUILD
#
# Writes RESULTS/energy/summary.csv (one row per scene, check and form
# factor) and the per-patch CSVs RESULTS/energy/raw/*.csv (not in git).
set -euo pipefail
results=$1
mode=$2
bin=$3/radfmm
n=$([ "$mode" = quick ] && echo 3000 || echo 20000)
out=$results/energy
mkdir -p "$out/raw"
json() { jq -r "$1" "$2"; }
summary=$out/summary.csv.tmp
echo "scene,n,check,form_factor,polygon_threshold,min,mean,median,p99,max,above_1,commit,dirty,date" > "$summary"
for ff in point polygon; do
  for scene in b b_closed; do
    echo "energy: furnace $scene N=$n $ff"
    "$bin" furnace -q --scene "scenes/$scene.json" --n "$n" --form-factor "$ff" \
      --out "$out/raw/furnace-$scene-$ff.csv" --json "$out/raw/furnace-$scene-$ff.json"
    j=$out/raw/furnace-$scene-$ff.json
    prov=$(json '[.provenance.git_commit, (.provenance.git_dirty|tostring), .provenance.date]|join(",")' "$j")
    checks=$([ "$scene" = b ] && echo row_sums || echo "row_sums furnace")  # B is open: no furnace
    for check in $checks; do
      sel=$([ $check = row_sums ] && echo .row_sums || echo .furnace.reflected_error)
      above=$([ $check = row_sums ] && json .row_sums_above_1 "$j" || echo "")
      echo "$scene,$(json .n "$j"),$check,$ff,$(json .polygon_threshold "$j"),$(json "$sel|[.min,.mean,.median,.p99,.max]|map(tostring)|join(\",\")" "$j"),$above,$prov" >> "$summary"
    done
  done
  echo "energy: solve b N=$n direct $ff --tol 1e-6"
  "$bin" solve -q --scene scenes/b.json --n "$n" --method direct --form-factor "$ff" --tol 1e-6 \
    --out "$out/raw/solve-b-$ff.csv" --metrics "$out/raw/solve-b-$ff.json"
done
# The point rule's misestimate of B's solution, against the polygon rule
"$bin" compare "$out/raw/solve-b-point.csv" "$out/raw/solve-b-polygon.csv" \
  --json "$out/raw/compare-b.json" > /dev/null
j=$out/raw/solve-b-polygon.json
prov=$(json '[.provenance.git_commit, (.provenance.git_dirty|tostring), .provenance.date]|join(",")' "$j")
echo "b,$(json .n "$j"),solution_point_minus_polygon,point,,,$(json .all.mean_abs "$out/raw/compare-b.json"),,,$(json .all.max_abs "$out/raw/compare-b.json"),,$prov" >> "$summary"
mv "$summary" "$out/summary.csv"
echo "energy: $out/summary.csv"
