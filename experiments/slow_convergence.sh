#!/usr/bin/env bash
# Issue 7, part 4: Jacobi against BiCGSTAB as the spectral radius q of D F
# goes to 1, on three scenes, direct method in double, one thread, --tol 1e-6:
#
# - room: a closed unit cube facing in (a box open at the top, closed by a
#   ceiling of five quads), lit only by the ceiling's central ninth (E = 1
#   there, 0 elsewhere), one reflectance for all patches. E is far from an
#   eigenvector of F, so this is the sweep that measures BiCGSTAB.
#   --form-factor polygon --polygon-threshold inf: every pair exact, so every
#   row of F sums to 1 in the closed room (measured, and written to the
#   summary), the spectral radius of D F is exactly the reflectance, and
#   reflectance q puts it at q. (The point rule's row sums in a cube exceed
#   1 by up to 20% at the concave edges, unevenly, so no single rescaling
#   would set its spectral radius.)
# - sphere (best case): a closed sphere facing in, E = 1, the point rule,
#   whose row sums inside a faceted sphere are a nearly uniform
#   1 + 2.65 / N: reflectance q / s for their mean s puts q of D F at about
#   q. There F_ij = A_j / (4 pi r^2) for every pair, F is nearly rank one
#   and E nearly its leading eigenvector: BiCGSTAB's best case.
# - B: scene B at its own reflectances, the point rule, for contrast.
#
# Each solve's error is against the other solver's solve at --tol 1e-12
# (Jacobi's rows against BiCGSTAB, BiCGSTAB's against Jacobi), so that no
# row is compared with its own iterates.
#
#   experiments/slow_convergence.sh RESULTS MODE BUILD
#
# RESULTS: results or results/quick; MODE: full (N = 2000, the room 768)
# or quick (N = 320); BUILD: the build folder holding radfmm. Writes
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

# N of the sphere and B; of the room, whose exact F is a stored N^2 matrix
# (an apply about 4 times the point rule's at the same N)
sphere_n=$([ "$mode" = quick ] && echo 320 || echo 2000)
room_n=$([ "$mode" = quick ] && echo 320 || echo 768)
tol=1e-6
ref_tol=1e-12
targets="0.5 0.9 0.99 0.999"
common=(--method direct --precision double --threads 1 -q)
point=(--form-factor point)
exact=(--form-factor polygon --polygon-threshold inf)

# The binary's commit; "-dirty" when built from a changed tree
build_commit=$("$bin" --version | sed -n 's/.*(commit \([^,]*\),.*/\1/p')
if [ "${FORCE:-0}" != 1 ] && [ -s "$out/summary.csv" ] && [ "${build_commit%-dirty}" = "$build_commit" ] &&
  awk -F, -v c="$build_commit" 'NR == 1 {for (i = 1; i <= NF; i++) col[$i] = i; next}
    $col["commit"] != c || $col["dirty"] != "false" || $col["n"] == "" || $col["true_residual"] == "" && $col["solver"] == "bicgstab" && $col["status"] == "ok" {bad = 1}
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

# The room's scene file with reflectance $1; emission $2 on the walls and the
# ceiling's outer quads (0 for the sweep, 1 to measure the row sums), 1 on
# the light, the ceiling's central ninth. Ceiling quads face down (-y).
room() {
  local r="\"reflectance\": [$1, $1, $1]" e="\"emission\": [$2, $2, $2]" a=0.3333333333 b=0.6666666667
  ceiling() { printf '  {"type": "quad", "name": "%s", %s, %s, "corners": [[%s, 1, %s], [%s, 1, %s], [%s, 1, %s], [%s, 1, %s]]}' \
    "$1" "$r" "$2" "$3" "$5" "$4" "$5" "$4" "$6" "$3" "$6"; }
  printf '{"format": "radfmm-scene", "version": 1, "name": "room", "shapes": [\n'
  printf '  {"type": "box", "name": "walls", "min": [0, 0, 0], "max": [1, 1, 1], "inward": true, "open": ["+y"], %s, %s},\n' "$r" "$e"
  ceiling near "$e" 0 1 0 "$a"; printf ',\n'
  ceiling far "$e" 0 1 "$b" 1; printf ',\n'
  ceiling left "$e" 0 "$a" "$a" "$b"; printf ',\n'
  ceiling right "$e" "$b" 1 "$a" "$b"; printf ',\n'
  ceiling light '"emission": [1, 1, 1]' "$a" "$b" "$a" "$b"; printf ']}\n'
}

# Row sums s_i of F (their mean and the largest |s_i - 1|) for a scene file with E = 1 everywhere
# and reflectance 0.5: after one Jacobi step R = 1 + 0.5 s_i. Args: scene
# file, form-factor options...
row_sums() {
  local scene=$1
  shift
  "$bin" solve --scene "$scene" --n "$n" "${common[@]}" "$@" --iterations 1 --out "$raw/calibrate.csv"
  awk -F, 'NR == 1 {for (i = 1; i <= NF; i++) if ($i == "r_r") c = i; next}
    {x = ($c - 1) / 0.5; sum += x; k++; d = x > 1 ? x - 1 : 1 - x; if (d > mx) mx = d}
    END {printf "%.10g %.10g", sum / k, mx}' "$raw/calibrate.csv"
}

summary=$out/summary.csv.tmp
echo "scene,q_target,reflectance,row_sum,row_sum_dev,form_factor,n,solver,tol,status,iterations,applies,solve_s,apply_median_s,rel_l2_error,reference,true_residual,q_measured,predicted_iterations,predicted_stop_iterations,commit,dirty,date" > "$summary"
failed=0

# One solver on one scene: a row of the summary, its error against the other
# solver's reference. Args: label scene q refl solver form-factor-options...
row() {
  local label=$1 scene=$2 q=$3 refl=$4 solver=$5 tag=$1-$3-$5
  shift 5
  local ff=$2${4:+-$4} m=$raw/$tag.json status=ok its="" applies="" secs="" apply="" err="" qm="" pred="" stop="" truth=""
  local other=$([ "$solver" = jacobi ] && echo bicgstab || echo jacobi)
  local ref=$raw/$label-$q-reference-$other.csv
  echo "[$label q=${q:--}] $solver" >&2
  if "$bin" solve --scene "$scene" --n "$n" "${common[@]}" "$@" --solver "$solver" --tol "$tol" \
    --out "$raw/$tag.csv" --metrics "$m" 2> "$raw/$tag.log"; then
    its=$(field iterations "$m")
    applies=$(field applies "$m")
    secs=$(field solve_seconds "$m")
    apply=$(apply_median "$m")
    truth=$(field true_residual "$m")
    [ -s "$ref" ] && err=$("$bin" compare "$raw/$tag.csv" "$ref" | awk '$1 == "all" {print $4}')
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
    [ "$label" = furnace ] && stop=$(awk -v q="$qm" -v t="$tol" 'BEGIN {printf "%.0f", log((1 - q) / t) / (1 - q)}')
  fi
  local prov=",,"
  [ -s "$m" ] && prov=$(provenance "$m")
  echo "$label,$q,$refl,$s_row,$s_dev,$ff,$n,$solver,$tol,$status,$its,$applies,$secs,$apply,$err,$other@$ref_tol,$truth,$qm,$pred,$stop,$prov" >> "$summary"
}

# The references for a scene: each solver at ref_tol (Jacobi with room for
# its ln((1 - q) / ref_tol) / (1 - q) steps). Args: label scene q
# form-factor-options...
references() {
  local label=$1 scene=$2 q=$3
  shift 3
  "$bin" solve --scene "$scene" --n "$n" "${common[@]}" "$@" --solver bicgstab --tol "$ref_tol" \
    --out "$raw/$label-$q-reference-bicgstab.csv" || failed=1
  "$bin" solve --scene "$scene" --n "$n" "${common[@]}" "$@" --solver jacobi --tol "$ref_tol" \
    --max-iterations 200000 --out "$raw/$label-$q-reference-jacobi.csv" || failed=1
}

# A sweep over q on one scene. Args: label scene-function form-factor-options...
sweep() {
  local label=$1 make=$2
  shift 2
  for q in $targets; do
    refl=$(awk -v q="$q" -v s="$s_row" 'BEGIN {printf "%.10g", q / s}')
    "$make" "$refl" 0 > "$raw/$label-$q.json"
    references "$label" "$raw/$label-$q.json" "$q" "$@"
    for solver in jacobi bicgstab; do row "$label" "$raw/$label-$q.json" "$q" "$refl" "$solver" "$@"; done
  done
}

n=$room_n
room 0.5 1 > "$raw/calibrate-room.json"
read -r s_row s_dev <<< "$(row_sums "$raw/calibrate-room.json" "${exact[@]}")"
echo "slow_convergence: N = $n, row sums of F in the room (exact): mean $s_row, largest |s_i - 1| $s_dev" >&2
sweep room room "${exact[@]}"

n=$sphere_n
furnace 0.5 > "$raw/calibrate-furnace.json"
read -r s_row s_dev <<< "$(row_sums "$raw/calibrate-furnace.json" "${point[@]}")"
echo "slow_convergence: N = $n, row sums of F in the sphere (point rule): mean $s_row, largest |s_i - 1| $s_dev" >&2
sweep furnace furnace "${point[@]}"

n=$sphere_n s_row="" s_dev=""
references b scenes/b.json "" "${point[@]}"
for solver in jacobi bicgstab; do row b scenes/b.json "" "" "$solver" "${point[@]}"; done

mv "$summary" "$out/summary.csv"
cat "$out/summary.csv" >&2
exit "$failed"
