#!/usr/bin/env bash
# The near-field rules against closed forms (issue 15): form factors of
# configurations from Howell's catalogue (reference-data.md), measured with
# the direct method as reference-data.md describes (receiver rho 0.5, emitter
# E 1, one Jacobi step, area-weighted mean of R / rho), with the point rule,
# issue 4's fixed threshold (4 sizes), the default --near-tol rule and every
# pair exact; the closed-cube furnace's largest error; and the cost of each
# rule on scene B (setup, median apply, stored and band pairs).
#
#   experiments/closed_forms.sh RESULTS MODE BUILD
#
# Writes RESULTS/closed_forms/{summary.csv,furnace.csv,cost.csv} and the
# report's tables RESULTS/closed_forms/{closed-forms-table.tex,
# near-tol-cost-table.tex} (experiments/report/build.sh copies them).
set -euo pipefail
results=$1
mode=$2
bin=$3/radfmm
out=$results/closed_forms
rm -rf "$out"
mkdir -p "$out/raw"
if [ "$mode" = quick ]; then per_plate="128 512"; cube_n="768 3072"; b_n=3000
else per_plate="128 512 2048"; cube_n="768 3072 6912 12288 27648"; b_n=20000; fi
# Every pair exact only where the O(N^2) pairs are cheap
exact_max_n=3100
json() { jq -r "$1" "$2"; }
prov() { json '[.provenance.git_commit, (.provenance.git_dirty|tostring), .provenance.date]|join(",")' "$1"; }
rule_flags() {
  case $1 in
    point) echo "--form-factor point" ;;
    threshold4) echo "--form-factor polygon --polygon-threshold 4" ;;
    default) echo "--form-factor polygon" ;;
    exact) echo "--form-factor polygon --polygon-threshold inf" ;;
  esac
}

quad() {  # corners p, p+u, p+u+v, p+v (front normal u x v); ${10}: rho/emission
  awk -v a="$1 $2 $3 $4 $5 $6 $7 $8 $9" -v m="${10}" 'BEGIN { split(a, v, " ")
    printf "{\"type\": \"quad\", %s, \"corners\": [[%g,%g,%g], [%g,%g,%g], [%g,%g,%g], [%g,%g,%g]]}\n", m,
      v[1], v[2], v[3], v[1]+v[4], v[2]+v[5], v[3]+v[6], v[1]+v[4]+v[7], v[2]+v[5]+v[8], v[3]+v[6]+v[9],
      v[1]+v[7], v[2]+v[8], v[3]+v[9] }'
}
disk() { echo "{\"type\": \"disk\", $4, \"center\": [0,0,$2], \"normal\": [0,0,$3], \"radius\": $1}"; }
recv='"reflectance": [0.5, 0.5, 0.5]'
emit='"reflectance": [0, 0, 0], "emission": [1, 1, 1]'
scene() { echo "{\"format\": \"radfmm-scene\", \"version\": 1, \"name\": \"$1\", \"shapes\": [$2, $3]}" > "$out/raw/$1.json"; }
# name, receiver, emitter, emitter/receiver area, closed form (awk expression)
scene perpendicular_1x1 "$(quad 0 0 0 1 0 0 0 1 0 "$recv")" "$(quad 0 0 0 0 1 0 0 0 1 "$emit")"
scene parallel_1x1_c1 "$(quad 0 0 0 1 0 0 0 1 0 "$recv")" "$(quad 0 0 1 0 1 0 1 0 0 "$emit")"
scene parallel_1x1.5_c0.5 "$(quad 0 0 0 1 0 0 0 1.5 0 "$recv")" "$(quad 0 0 0.5 0 1.5 0 1 0 0 "$emit")"
scene disks_1_1_1 "$(disk 1 0 1 "$recv")" "$(disk 1 1 -1 "$emit")"
scene disk_0.5_under_1_at_0.25 "$(disk 0.5 0 1 "$recv")" "$(disk 1 0.25 -1 "$emit")"
configs="perpendicular_1x1:1:perp,1,1,1 parallel_1x1_c1:1:par,1,1,1 parallel_1x1.5_c0.5:1:par,1,1.5,0.5 disks_1_1_1:1:disk,1,1,1 disk_0.5_under_1_at_0.25:4:disk,0.5,1,0.25"

# The closed forms (reference-data.md; Howell C-11, C-14), in awk
closed_form() {
  awk -v spec="$1" 'function atan(x) { return atan2(x, 1) }
    BEGIN { split(spec, a, ","); pi = atan2(0, -1)
      if (a[1] == "par") { X = a[2] / a[4]; Y = a[3] / a[4]
        F = 2 / (pi * X * Y) * (log(sqrt((1 + X*X) * (1 + Y*Y) / (1 + X*X + Y*Y))) \
            + X * sqrt(1 + Y*Y) * atan(X / sqrt(1 + Y*Y)) + Y * sqrt(1 + X*X) * atan(Y / sqrt(1 + X*X)) \
            - X * atan(X) - Y * atan(Y)) }
      if (a[1] == "disk") { R1 = a[2] / a[4]; R2 = a[3] / a[4]; X = 1 + (1 + R2*R2) / (R1*R1)
        F = (X - sqrt(X*X - 4 * (R2/R1)^2)) / 2 }
      if (a[1] == "perp") { W = a[3] / a[2]; H = a[4] / a[2]; s = sqrt(H*H + W*W)
        F = (W * atan(1/W) + H * atan(1/H) - s * atan(1/s) + 0.25 * (log((1+W*W)*(1+H*H)/(1+W*W+H*H)) \
            + W*W * log(W*W*(1+W*W+H*H)/((1+W*W)*(W*W+H*H))) + H*H * log(H*H*(1+H*H+W*W)/((1+H*H)*(H*H+W*W))))) / (pi * W) }
      printf "%.9f\n", F }'
}

echo "config,receiver_triangles,n,rule,form_factor,closed_form,rel_error,commit,dirty,date" > "$out/summary.csv"
for c in $configs; do
  name=${c%%:*}; rest=${c#*:}; ratio=${rest%%:*}; spec=${rest#*:}
  exact=$(closed_form "$spec")
  for m in $per_plate; do
    n=$(( m * (1 + ratio) ))
    for rule in point threshold4 default exact; do
      [ "$rule" = exact ] && [ "$n" -gt "$exact_max_n" ] && continue
      base=$out/raw/$name-$m-$rule
      echo "closed_forms: $name ~$m per plate, $rule"
      # shellcheck disable=SC2046
      "$bin" solve -q --scene "$out/raw/$name.json" --n "$n" --method direct --precision double \
        $(rule_flags "$rule") --iterations 1 --out "$base.csv" --metrics "$base.json"
      awk -F, -v exact="$exact" -v name="$name" -v rule="$rule" -v prov="$(prov "$base.json")" '
        NR == 1 { for (k = 1; k <= NF; ++k) col[$k] = k; next }
        { ++n } $col["rho_r"] > 0 { w += $col["area"] * $col["r_r"] / $col["rho_r"]; a += $col["area"]; ++m }
        END { f = w / a; printf "%s,%d,%d,%s,%.9f,%.9f,%.6e,%s\n", name, m, n, rule, f, exact, f / exact - 1, prov }' \
        "$base.csv" >> "$out/summary.csv"
    done
  done
done

# The closed cube's furnace (6 inward quads, E = 1, rho = 0.5, 6 steps)
printf '{"format": "radfmm-scene", "version": 1, "name": "cube", "shapes": [{"type": "box", "min": [0,0,0], "max": [1,1,1], "inward": true, "reflectance": [0.5,0.5,0.5], "emission": [1,1,1]}]}\n' > "$out/raw/cube.json"
echo "n,rule,max_reflected_error,mean_reflected_error,max_row_sum,commit,dirty,date" > "$out/furnace.csv"
for n in $cube_n; do
  for rule in point threshold4 default exact; do
    [ "$rule" = exact ] && [ "$n" -gt "$exact_max_n" ] && continue
    j=$out/raw/cube-$n-$rule.json
    echo "closed_forms: cube furnace N=$n $rule"
    # shellcheck disable=SC2046
    "$bin" furnace -q --scene "$out/raw/cube.json" --n "$n" $(rule_flags "$rule") --json "$j"
    echo "$(json .n "$j"),$rule,$(json '[.furnace.reflected_error.max, .furnace.reflected_error.mean, .row_sums.max]|map(tostring)|join(",")' "$j"),$(prov "$j")" >> "$out/furnace.csv"
  done
done

# Cost of each rule on scene B (direct, float, 3 iterations)
echo "scene,n,rule,setup_seconds,apply_seconds_median,exact_pairs,band_pairs,commit,dirty,date" > "$out/cost.csv"
for rule in point threshold4 default; do
  j=$out/raw/cost-b-$rule.json
  echo "closed_forms: cost on B N=$b_n $rule"
  # shellcheck disable=SC2046
  "$bin" solve -q --scene scenes/b.json --n "$b_n" --method direct $(rule_flags "$rule") \
    --iterations 3 --out "${j%.json}.csv" --metrics "$j"
  echo "b,$(json .n "$j"),$rule,$(json '[.setup_seconds, (.apply_seconds|sort|.[length/2|floor]), (.parameters.near_exact_pairs // 0), (.parameters.near_band_pairs // 0)]|map(tostring)|join(",")' "$j"),$(prov "$j")" >> "$out/cost.csv"
done

# The report's tables
awk -F, 'function pct(x) { return x == "" ? "--" : sprintf("%+.3f", 100 * x) }
  BEGIN { print "% Generated by experiments/closed_forms.sh; do not edit."
    print "\\begin{tabular}{lrrrrr}\\toprule"
    print "configuration & receiver triangles & point & threshold 4 & default & exact \\\\\\midrule" }
  FNR == 1 { next }
  { key = $1 "," $2; if (!(key in seen)) { seen[key] = 1; order[++k] = key }; e[key, $4] = $7 }
  END { for (i = 1; i <= k; ++i) { split(order[i], p, ","); name = p[1]; gsub(/_/, "\\_", name)
      printf "%s & %s & %s & %s & %s & %s \\\\\n", name, p[2], pct(e[order[i], "point"]),
        pct(e[order[i], "threshold4"]), pct(e[order[i], "default"]), pct(e[order[i], "exact"]) }
    print "\\bottomrule\\end{tabular}" }' "$out/summary.csv" > "$out/closed-forms-table.tex"
{
  awk -F, 'function pct(x) { return x == "" ? "--" : sprintf("%.3f", 100 * x) }
    BEGIN { print "\\medskip"; print "\\begin{tabular}{lrrrr}\\toprule"
      print "closed cube, N & point & threshold 4 & default & exact \\\\\\midrule" }
    FNR == 1 { next }
    { if (!($1 in seen)) { seen[$1] = 1; order[++k] = $1 }; e[$1, $2] = $3 }
    END { for (i = 1; i <= k; ++i) printf "furnace max error, %s & %s & %s & %s & %s \\\\\n", order[i],
        pct(e[order[i], "point"]), pct(e[order[i], "threshold4"]), pct(e[order[i], "default"]), pct(e[order[i], "exact"])
      print "\\bottomrule\\end{tabular}" }' "$out/furnace.csv"
} >> "$out/closed-forms-table.tex"
awk -F, 'BEGIN { print "% Generated by experiments/closed_forms.sh; do not edit."
    print "\\begin{tabular}{lrrrrr}\\toprule"
    print "rule & N & setup (s) & apply (s) & stored pairs & band pairs \\\\\\midrule" }
  FNR == 1 { next }
  { if ($3 == "point") base = $5
    printf "%s & %d & %.2f & %.3f (%.2f$\\times$) & %d & %d \\\\\n", $3, $2, $4, $5, $5 / base, $6, $7 }
  END { print "\\bottomrule\\end{tabular}" }' "$out/cost.csv" > "$out/near-tol-cost-table.tex"
echo "closed_forms: $out/summary.csv"
