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
rm -rf "$out/raw" "$out/summary.csv"  # nothing of an earlier run is reused
mkdir -p "$out/raw"
json() { jq -r "$1" "$2"; }
summary=$out/summary.csv.tmp
echo "scene,n,check,form_factor,polygon_threshold,min,mean,median,p99,max,above_1,stored_pairs,commit,dirty,date" > "$summary"

# furnace_rows SCENE N FORMFACTOR THRESHOLD CHECKS...: one furnace run, a row
# per check (named $prefix CHECK; the threshold sweep's rows say sweep_)
furnace_rows() {
  local scene=$1 size=$2 ff=$3 t=$4
  shift 4
  local j=$out/raw/$prefix''furnace-$scene-$size-$ff-$t.json
  echo "energy: furnace $scene N=$size $ff threshold $t"
  local rule=(--form-factor "$ff")
  # The point rule takes no threshold; "4" for polygon is issue 4's rule
  [ "$ff" = point ] || rule+=(--polygon-threshold "$t")
  "$bin" furnace -q --scene "$scene_dir/$scene.json" --n "$size" "${rule[@]}" \
    --out "${j%.json}.csv" --json "$j"
  local prov pairs
  prov=$(json '[.provenance.git_commit, (.provenance.git_dirty|tostring), .provenance.date]|join(",")' "$j")
  pairs=$(json '.parameters.near_exact_pairs // 0' "$j")
  for check in "$@"; do
    local sel=.row_sums above=""
    [ "$check" = furnace ] && sel=.furnace.reflected_error
    [ "$check" = row_sums ] && above=$(json .row_sums_above_1 "$j")
    echo "$scene,$(json .n "$j"),$prefix$check,$ff,$(json .polygon_threshold "$j"),$(json "$sel|[.min,.mean,.median,.p99,.max]|map(tostring)|join(\",\")" "$j"),$above,$pairs,$prov" >> "$summary"
  done
}
scene_dir=scenes
prefix=""
for ff in point polygon; do
  furnace_rows b "$n" $ff 4 row_sums  # B is open: no furnace
  furnace_rows b_closed "$n" $ff 4 row_sums furnace
  echo "energy: solve b N=$n direct $ff --tol 1e-6"
  rule=(--form-factor "$ff")
  [ "$ff" = point ] || rule+=(--polygon-threshold 4)
  "$bin" solve -q --scene scenes/b.json --n "$n" --method direct "${rule[@]}" --tol 1e-6 \
    --out "$out/raw/solve-b-$ff.csv" --metrics "$out/raw/solve-b-$ff.json"
done
# The polygon threshold, swept: how close to 1 the row sums and the furnace
# come, for how many stored pairs (the default's measurement). A closed cube
# at N = 768 (every pair exact is affordable there) and B closed.
scene_dir=$out/raw
prefix=sweep_
printf '{"format": "radfmm-scene", "version": 1, "name": "cube", "shapes": [{"type": "box", "min": [0,0,0], "max": [1,1,1], "inward": true, "reflectance": [0.5,0.5,0.5]}]}\n' > "$scene_dir/cube.json"
cp scenes/b_closed.json "$scene_dir/b_closed.json"
for t in 1 2 4 8 inf; do furnace_rows cube 768 polygon "$t" row_sums furnace; done
furnace_rows cube 768 point 4 row_sums furnace
for t in 1 2 4 8; do furnace_rows b_closed "$n" polygon "$t" row_sums furnace; done
# The point rule's misestimate of B's solution, against the polygon rule
"$bin" compare "$out/raw/solve-b-point.csv" "$out/raw/solve-b-polygon.csv" \
  --json "$out/raw/compare-b.json" > /dev/null
j=$out/raw/solve-b-polygon.json
prov=$(json '[.provenance.git_commit, (.provenance.git_dirty|tostring), .provenance.date]|join(",")' "$j")
echo "b,$(json .n "$j"),solution_point_minus_polygon,point,,,$(json .all.mean_abs "$out/raw/compare-b.json"),,,$(json .all.max_abs "$out/raw/compare-b.json"),,,$prov" >> "$summary"
mv "$summary" "$out/summary.csv"
echo "energy: $out/summary.csv"
