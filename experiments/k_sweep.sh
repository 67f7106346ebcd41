#!/usr/bin/env bash
# Is the cost model's K near the fastest K? For scenes A and B at each N and
# each box method, the modelled kernel evaluations and the measured median
# time per iteration for K = 2..KMAX, and the K the model picks by itself.
#
#   experiments/k_sweep.sh [N ...]        (default: 20000 100000; KMAX=10)
#
# Writes results/k_sweep/summary.csv (one row per configuration).
set -euo pipefail
cd "$(dirname "$0")/.."
. experiments/lib.sh
bin=build/radfmm
[ -x "$bin" ] || { echo "k_sweep.sh: build first (make build)" >&2; exit 1; }
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(20000 100000)
kmax=${KMAX:-10}
out=results/k_sweep
mkdir -p "$out/raw"
summary=$out/summary.csv.tmp
echo "scene,n,method,k,chosen_by_model,modelled_evaluations,apply_median_s,commit,dirty,date" > "$summary"
for scene in a b; do
  for n in "${sizes[@]}"; do
    for method in pre-fmm-s pre-fmm-r slfmm; do
      for k in auto $(seq 2 "$kmax"); do
        echo "[$scene N=$n $method] K=$k" >&2
        m=$out/raw/$scene-$n-$method-$k.json
        boxes=$([ "$k" = auto ] && echo 0 || echo "$k")
        "$bin" solve -q --scene scenes/$scene.json --n "$n" --method "$method" --form-factor point --boxes "$boxes" \
          --iterations 3 --out "$out/raw/last.csv" --metrics "$m"
        echo "$scene,$n,$method,$(field boxes "$m"),$([ "$k" = auto ] && echo yes || echo no),$(field modelled_kernel_evaluations "$m"),$(apply_median "$m"),$(provenance "$m")" >> "$summary"
      done
    done
  done
done
mv "$summary" "$out/summary.csv"
column -s, -t < "$out/summary.csv"
