#!/usr/bin/env bash
# Issue 7, part 4: Jacobi against BiCGSTAB as the spectral radius q of D F
# goes to 1. The furnace: a closed sphere facing in, E = 1, one reflectance
# for all patches, set to q / s for the mean row sum s of F (the point rule's
# row sums inside a faceted sphere are about 1 + 2.65 / N, so reflectance q
# itself would put q above 1 for q = 0.999 at these N). Then scene B at its
# own reflectances, for contrast. Direct method in double, one thread, --tol
# 1e-6; the error of each solve against a BiCGSTAB solve at --tol 1e-12.
#
#   experiments/slow_convergence.sh RESULTS MODE BUILD
#
# RESULTS: results or results/quick; MODE: full (N = 2000) or quick
# (N = 320); BUILD: the build folder holding radfmm. Writes
# RESULTS/slow_convergence/summary.csv, one row per scene, q and solver;
# per-run CSVs and metrics in raw/. Reuses the summary when every row is
# of the binary's commit with a clean tree, unless FORCE=1. Run from the
# repository root. Exits 1 when a run failed (its row says so).
set -euo pipefail
results=$1
mode=$2
build=$3
bin=$build/radfmm
[ -x "$bin" ] || { echo "slow_convergence.sh: no $bin (make build)" >&2; exit 1; }
out=$results/slow_convergence
raw=$out/raw
mkdir -p "$raw"
. experiments/lib.sh

n=$([ "$mode" = quick ] && echo 320 || echo 2000)
tol=1e-6
ref_tol=1e-12
targets="0.5 0.9 0.99 0.999"
common=(--n "$n" --method direct --form-factor point --precision double --threads 1 -q)

# The binary's commit; "-dirty" when built from a changed tree
build_commit=$("$bin" --version | sed -n 's/.*(commit \([^,]*\),.*/\1/p')
if [ "${FORCE:-0}" != 1 ] && [ -s "$out/summary.csv" ] && [ "${build_commit%-dirty}" = "$build_commit" ] &&
  awk -F, -v c="$build_commit" 'NR == 1 {for (i = 1; i <= NF; i++) col[$i] = i; next}
    $col["commit"] != c || $col["dirty"] != "false" || $col["n"] == "" {bad = 1}
    END {exit bad || NR < 2}' "$out/summary.csv"; then
  echo "slow_convergence: reused $out/summary.csv (commit $build_commit)" >&2
  exit 0
fi

# The furnace's scene file with reflectance $1
furnace() {
  printf '{"format": "radfmm-scene", "version": 1, "name": "furnace", "shapes": [\n'
  printf '  {"type": "sphere", "center": [0, 0, 0], "radius": 1, "inward": true,\n'
  printf '   "reflectance": [%s, %s, %s], "emission": [1, 1, 1]}]}\n' "$1" "$1" "$1"
}

# Mean row sum of F: after one Jacobi step R = 1 + rho s_i
furnace 0.5 > "$raw/calibrate.json"
"$bin" solve --scene "$raw/calibrate.json" "${common[@]}" --iterations 1 --out "$raw/calibrate.csv"
s=$(awk -F, 'NR == 1 {for (i = 1; i <= NF; i++) if ($i == "r_r") c = i; next}
  {sum += ($c - 1) / 0.5; k++} END {printf "%.10g", sum / k}' "$raw/calibrate.csv")
echo "slow_convergence: N = $n, mean row sum of F in the sphere $s" >&2

summary=$out/summary.csv.tmp
echo "scene,q_target,reflectance,row_sum,n,solver,tol,status,iterations,applies,solve_s,apply_median_s,rel_l2_error,q_measured,predicted_iterations,predicted_stop_iterations,commit,dirty,date" > "$summary"
failed=0

# One solver on one scene: a row of the summary. Args: label scene q refl solver
row() {
  local label=$1 scene=$2 q=$3 refl=$4 solver=$5 tag=$1-$3-$5
  local m=$raw/$tag.json status=ok its="" applies="" secs="" apply="" err="" qm="" pred="" stop=""
  echo "[$label q=${q:--}] $solver" >&2
  if "$bin" solve --scene "$scene" "${common[@]}" --solver "$solver" --tol "$tol" \
    --out "$raw/$tag.csv" --metrics "$m" 2> "$raw/$tag.log"; then
    its=$(field iterations "$m")
    applies=$(field applies "$m")
    secs=$(field solve_seconds "$m")
    apply=$(apply_median "$m")
    err=$("$bin" compare "$raw/$tag.csv" "$raw/$label-$q-reference.csv" | awk '$1 == "all" {print $4}')
  else
    status=failed
    failed=1
    sed 's/^/  /' "$raw/$tag.log" >&2
  fi
  if [ "$solver" = jacobi ] && [ "$status" = ok ]; then
    # q from the last steps: the update shrinks by q per step once the
    # slowest mode dominates
    qm=$(tr -d '\n ' < "$m" | grep -o '"update_sizes":\[[^]]*\]' | sed 's/.*\[//; s/\]//' |
      awk -F, '{k = NF; w = int(k / 2); if (w > 100) w = 100
        if (w > 0 && $(k - w) > 0) printf "%.6f", ($k / $(k - w)) ^ (1 / w)}')
  fi
  # Jacobi's steps predicted from the measured q: ln(1/tol) / (1 - q) cut the
  # error by tol; in the furnace, where |R| = |E| / (1 - q), its stopping
  # measure (the update over |R|) is met after ln((1 - q) / tol) / (1 - q)
  if [ -n "$qm" ]; then
    pred=$(awk -v q="$qm" -v t="$tol" 'BEGIN {printf "%.0f", log(1 / t) / (1 - q)}')
    [ -n "$q" ] && stop=$(awk -v q="$qm" -v t="$tol" 'BEGIN {printf "%.0f", log((1 - q) / t) / (1 - q)}')
  fi
  local prov=",,"
  [ -s "$m" ] && prov=$(provenance "$m")
  echo "$label,$q,$refl,$s_row,$n,$solver,$tol,$status,$its,$applies,$secs,$apply,$err,$qm,$pred,$stop,$prov" >> "$summary"
}

# The reference for a scene: BiCGSTAB at ref_tol
reference() {
  "$bin" solve --scene "$2" "${common[@]}" --solver bicgstab --tol "$ref_tol" \
    --out "$raw/$1-$3-reference.csv" || { failed=1; return 1; }
}

for q in $targets; do
  refl=$(awk -v q="$q" -v s="$s" 'BEGIN {printf "%.10g", q / s}')
  furnace "$refl" > "$raw/furnace-$q.json"
  s_row=$s
  if reference furnace "$raw/furnace-$q.json" "$q"; then
    for solver in jacobi bicgstab; do row furnace "$raw/furnace-$q.json" "$q" "$refl" "$solver"; done
  fi
done
s_row=""
if reference b scenes/b.json ""; then
  for solver in jacobi bicgstab; do row b scenes/b.json "" "" "$solver"; done
fi

mv "$summary" "$out/summary.csv"
column -s, -t < "$out/summary.csv" >&2
exit "$failed"
