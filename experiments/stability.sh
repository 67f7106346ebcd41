#!/usr/bin/env bash
# Stability at the extremes (issue 7, parts 1-2): each row one parameter or
# geometry pushed to a limit, run through the CLI, with what the method does
# there (exact, degraded, refused, diverged: the CLI's own message), its
# error against the direct method (double, same form factor, 3 iterations)
# and its fits' condition numbers. tests/test_extremes.cpp asserts the same
# behaviours at a smaller N.
#
#   experiments/stability.sh RESULTS MODE BUILD
#
# Writes RESULTS/stability/summary.csv (one row per case); the runs' files
# go to RESULTS/stability/raw/ (not in git).
set -euo pipefail
results=$1
mode=$2
bin=$3/radfmm
n=$([ "$mode" = quick ] && echo 3000 || echo 20000)
out=$results/stability
raw=$out/raw
# Nothing of an earlier run is reused: references, outputs, the summary
rm -rf "$raw" "$out/summary.csv"
mkdir -p "$raw"
crashed=0
summary=$out/summary.csv.tmp
echo "group,parameter,value,scene,n,method,form_factor,outcome,max_abs,cond_max,kept_cond_max,rank_max,message,commit,dirty,date" > "$summary"
version=$("$bin" --version | sed -n 's/.*(commit \([^,]*\),.*/\1/p')
commit=${version%-dirty}
dirty=$([ "$commit" = "$version" ] && echo false || echo true)
stamp="$commit,$dirty,$(date -u +%Y-%m-%dT%H:%M:%SZ)"

# Direct references (double, 3 iterations) per scene file and form factor
reference() {  # SCENEFILE FORMFACTOR -> path of the result CSV
  local ref=$raw/ref-$(basename "$1" .json)-$2-$rown.csv
  [ -s "$ref" ] || "$bin" solve -q --scene "$1" --n "$rown" --method direct --precision double \
    --form-factor "$2" --iterations 3 --out "$ref"
  echo "$ref"
}

# row GROUP PARAMETER VALUE SCENEFILE METHOD FORMFACTOR -- SOLVE-OPTIONS...
row() {
  local group=$1 parameter=$2 value=$3 scene=$4 method=$5 ff=$6
  shift 7
  local tag
  tag=$raw/$(printf '%s' "$group-$parameter-$value-$method-$ff" | tr '/;() ' '_____')
  echo "stability: $group $parameter = $value ($method, $(basename "$scene" .json))"
  local outcome message="" maxabs="" cond="" kept="" rank="" rc=0
  rm -f "$tag.csv" "$tag.json" "$tag.err"
  if "$bin" solve -q --scene "$scene" --n "$rown" --method "$method" --form-factor "$ff" "$@" \
      --out "$tag.csv" --metrics "$tag.json" 2> "$tag.err"; then
    outcome=ok
    if [[ " $* " == *" --iterations 3 "* ]]; then
      maxabs=$({ "$bin" compare "$tag.csv" "$(reference "$scene" "$ff")" || true; } | awk '$1 == "all" {print $2}')
    fi
    local fits='[.parameters.s_fits, .parameters.r_fits | select(. != null)]'
    # A singular fit's condition number is infinite: JSON writes null, shown as inf
    cond=$(jq -r "$fits | map(.condition_number.max) | if length == 0 then empty elif any(. == null) then \"inf\" else max end" "$tag.json")
    kept=$(jq -r "$fits | map(.kept_condition_number.max // empty) | max // empty" "$tag.json")
    rank=$(jq -r "$fits | map(.rank.max // empty) | max // empty" "$tag.json")
    local its
    its=$(jq -r '.iterations' "$tag.json")
    [ "$(jq -r '.converged' "$tag.json")" = true ] && message="converged in $its iterations ($(jq -r '.applies // .iterations' "$tag.json") applies)"
  else
    rc=$?
    # 2: refused input; 3: the solve failed (diverged, or its cap); else a crash
    case $rc in
      2) outcome=refused ;;
      3) outcome="not solved" ;;
      *) outcome="CRASH (exit $rc)"; crashed=1 ;;
    esac
    # The message's first sentence
    message=$(sed -n 's/^radfmm: [a-z ]*: //p' "$tag.err" | head -1 | sed 's/\. .*//; s/;.*//')
  fi
  message=${message//,/;}
  echo "$group,$parameter,$value,$(basename "$scene" .json),$rown,$method,$ff,$outcome,$maxabs,$cond,$kept,$rank,$message,$stamp" >> "$summary"
}

rown=$n  # the N of the next rows
A=scenes/a.json
B=scenes/b.json
fixed=(--iterations 3)
# Box and surface parameters: SLFMM on scene A, the point rule (the seed's)
for k in 1 40; do row boxes K "$k" $A slfmm point -- "${fixed[@]}" --boxes "$k"; done
row boxes K auto $A slfmm point -- "${fixed[@]}"
for p in 1 80 100000; do row proxies P "$p" $A slfmm point -- "${fixed[@]}" --proxies "$p" --checks $((4 * p)); done
for m in 10 79 320 1600; do row checks M "$m" $A slfmm point -- "${fixed[@]}" --checks "$m"; done
for r in 1.7 1.7320509 2.95 5.196 100; do row radius "radius/h" "$r" $A slfmm point -- "${fixed[@]}" --radius "$r"; done
for c in 0 1e-12 1e-9 1e-6 1e-4 1e-3 1e-2 1e-1 0.5; do
  for m in pre-fmm-s pre-fmm-r slfmm; do row cutoff "fit cutoff" "$c" $A "$m" point -- "${fixed[@]}" --fit-cutoff "$c"; done
done
for pr in float double; do row precision precision "$pr" $B slfmm point -- "${fixed[@]}" --precision "$pr"; done

# Reflectance and emission
scene_file() {  # NAME SHAPE-JSON -> a scene file in raw/
  printf '{"format": "radfmm-scene", "version": 1, "name": "%s", "shapes": [%s]}\n' "$1" "$2" > "$raw/$1.json"
  echo "$raw/$1.json"
}
cube() { scene_file "cube-$1" "{\"type\": \"box\", \"min\": [0,0,0], \"max\": [1,1,1], \"inward\": true, \"reflectance\": [$1,$1,$1], \"emission\": [1,1,1]}"; }
sphere() { scene_file "sphere-$1" "{\"type\": \"sphere\", \"center\": [0,0,0], \"radius\": 1, \"inward\": true, \"reflectance\": [$1,$1,$1], \"emission\": [1,1,1]}"; }
# Slow convergence is a property of rho, not of N: these rows run at a
# smaller N, so that 2,000 capped Jacobi steps stay short.
# (3,072 in both modes: at 768 the default polygon threshold leaves the
# sphere's row sums at 1.0014, so rho = 0.999 diverges there too.)
rown=3072
# Jacobi's cap: about ln(1e6) / (1 - q) steps are needed at q = 0.999 (in
# full mode it is given them; QUICK shows the capped outcome)
cap=$([ "$mode" = quick ] && echo 2000 || echo 20000)
row rho rho 0 "$(cube 0)" direct point -- --tol 1e-6
row emission E 0 "$(scene_file dark '{"type": "box", "min": [0,0,0], "max": [1,1,1], "inward": true, "reflectance": [0.5,0.5,0.5]}')" direct point -- --tol 1e-6
for ff in point polygon; do
  row rho "rho (closed sphere)" 0.999 "$(sphere 0.999)" direct $ff -- --tol 1e-6 --max-iterations "$cap"
  row rho "rho (closed sphere; bicgstab)" 0.999 "$(sphere 0.999)" direct $ff -- --tol 1e-6 --solver bicgstab
  # In float the operator's rounding (1e-7), amplified by 1 / (1 - q), can
  # keep the true residual above 1e-6: double shows the solver's own limit
  row rho "rho (closed sphere; bicgstab double)" 0.999 "$(sphere 0.999)" direct $ff -- --tol 1e-6 --solver bicgstab --precision double
  row rho "rho (closed cube)" 0.999 "$(cube 0.999)" direct $ff -- --tol 1e-6 --max-iterations "$cap"
  row rho "rho (closed cube; bicgstab)" 0.999 "$(cube 0.999)" direct $ff -- --tol 1e-6 --solver bicgstab
  row rho "rho (closed cube; bicgstab double)" 0.999 "$(cube 0.999)" direct $ff -- --tol 1e-6 --solver bicgstab --precision double
done

# Geometry
rown=$n
row geometry "one plane" "quad" "$(scene_file plane '{"type": "quad", "corners": [[0,0,0],[2,0,0],[2,1,0],[0,1,0]], "reflectance": [0.5,0.5,0.5], "emission": [1,1,1]}')" slfmm point -- "${fixed[@]}"
for ff in point polygon; do
  "$bin" solve -q --scene $B --n "$n" --method slfmm --form-factor $ff "${fixed[@]}" \
    --out "$raw/b-unscaled-$ff.csv"
done
for s in 1e-8 1e8; do
  jq --argjson s "$s" '.name = "B scaled" | del(.camera) | .shapes |= map(.corners |= map(map(. * $s)))' $B > "$raw/b-scaled-$s.json"
  for ff in point polygon; do
    row geometry "scale" "$s" "$raw/b-scaled-$s.json" slfmm $ff -- "${fixed[@]}"
    # The scale must not change the result: the difference from scale 1, as the message
    # (`radfmm compare` refuses meshes whose centres differ: compare R by row)
    [ -s "$raw/geometry-scale-$s-slfmm-$ff.csv" ] || continue
    d=$(paste -d, "$raw/geometry-scale-$s-slfmm-$ff.csv" "$raw/b-unscaled-$ff.csv" | awk -F, '
      NR == 1 {h = NF / 2; for (i = 1; i <= h; i++) if ($i ~ /^r_[rgb]$/) c[i] = 1; next}
      {for (i in c) {x = $i - $(i + h); if (x < 0) x = -x; if (x > m) m = x}}
      END {printf "%.3e", m}')
    awk -F, -v OFS=, -v d="$d" 'NR == FNR {last = FNR; next} FNR == last {$13 = "max abs difference from scale 1: " d} {print}' \
      "$summary" "$summary" > "$summary.2" && mv "$summary.2" "$summary"
  done
done
mv "$summary" "$out/summary.csv"
echo "stability: $out/summary.csv"
if [ "$crashed" = 1 ]; then echo "stability: a case crashed (CRASH rows in the summary)" >&2; exit 1; fi
