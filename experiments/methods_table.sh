#!/usr/bin/env bash
# The table of issue 3: for scenes A and B at each N, the direct method and
# the three box methods with their defaults (the seed's strategies, K from
# the cost model), and mlfmm with its defaults (no K: the column is empty),
# 3 Jacobi iterations: setup, median time per iteration,
# speed-up over direct, and max abs / mean abs error against direct.
#
#   experiments/methods_table.sh [N ...]        (default: 20000 100000)
#
# Writes results/methods_table/summary.csv (one row per configuration, with
# the commit) and prints it. Per-patch CSVs go to results/methods_table/raw/.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/radfmm
[ -x "$bin" ] || { echo "methods_table.sh: build first (make build)" >&2; exit 1; }
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(20000 100000)
out=results/methods_table
raw=$out/raw
mkdir -p "$raw"
summary=$out/summary.csv.tmp
echo "scene,n,method,k,setup_s,apply_median_s,speedup,max_abs,mean_abs,commit,dirty,date" > "$summary"

. experiments/lib.sh

for scene in a b; do
  for n in "${sizes[@]}"; do
    direct_apply=""
    for method in direct pre-fmm-s pre-fmm-r slfmm mlfmm; do
      tag=$scene-$n-$method
      echo "[$scene N=$n] $method" >&2
      "$bin" solve -q --scene scenes/$scene.json --n "$n" --method "$method" --form-factor point --iterations 3 \
        --out "$raw/$tag.csv" --metrics "$raw/$tag.json"
      m=$raw/$tag.json
      apply=$(apply_median "$m")
      setup=$(field setup_seconds "$m")
      k=$(field boxes "$m"); k=${k:-}
      [ "$method" = direct ] && direct_apply=$apply
      speedup=$(awk -v d="$direct_apply" -v a="$apply" 'BEGIN {printf "%.2f", d / a}')
      if [ "$method" = direct ]; then maxabs=0; meanabs=0; else
        read -r maxabs meanabs < <("$bin" compare "$raw/$tag.csv" "$raw/$scene-$n-direct.csv" |
                                  awk '$1 == "all" {print $2, $3}')
      fi
      echo "$scene,$n,$method,$k,$setup,$apply,$speedup,$maxabs,$meanabs,$(provenance "$m")" >> "$summary"
    done
  done
done
mv "$summary" "$out/summary.csv"
column -s, -t < "$out/summary.csv"
