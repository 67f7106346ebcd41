#!/usr/bin/env bash
# Scene C (the Cornell box with its blocks) rendered by `radfmm render`
# from solves run here: the direct method without visibility (the seed's
# model: no shadows) and with --visibility rays (the default k), and a box
# method with the same rays as an error map against that direct result.
# Also appends the numbers the caption quotes to GENERATED/numbers.tex.
#
#   experiments/report/visibility_figures.sh MODE BUILD GENERATED FIGURES
#
# MODE quick: N = 1,500 and 480-pixel images with one ray per pixel; full:
# N = 5,000 (the direct method with rays is O(N^2 k): about 10 s here, where
# figures.sh's N = 20,000 would take minutes), 1024 pixels, 2 x 2 rays per
# pixel. Run from the repository root.
set -euo pipefail
here=$(dirname "$0")
# shellcheck source=experiments/report/figure_args.sh
. "$here/figure_args.sh" "$@"

if [ "$mode" = quick ]; then n=1500; else n=5000; fi
# As figures.sh: fixed Jacobi steps, the same for the method and its reference
iterations=20
# The fast method shown: the single-level FMM, which the visibility table
# measures too (mlfmm models visibility since session 7, but visibility.sh
# has no mlfmm rows yet; once it has, mlfmm is the one to show)
method=slfmm
# The error map's scale: logarithmic, 4 decades up to one step of an 8-bit
# channel (the seed's visible threshold; larger errors show its colour)
error_max=$(awk 'BEGIN { printf "%.6g", 1 / 255 }')
error_decades=4

solve() { "$bin" solve -q --scene scenes/c.json --n "$n" --iterations "$iterations" "$@"; }
render() { "$bin" render -q --scene scenes/c.json --n "$n" --width "$width" --samples "$samples" "$@"; }

for v in none rays; do
  solve --method direct --visibility "$v" --out "$data/visibility-c-direct-$v.csv"
  render --radiosity "$data/visibility-c-direct-$v.csv" --out "$fig/visibility-c-$v.png"
done
solve --method "$method" --visibility rays --out "$data/visibility-c-$method-rays.csv"
render --radiosity "$data/visibility-c-$method-rays.csv" --error-against "$data/visibility-c-direct-rays.csv" \
  --error-max "$error_max" --error-decades "$error_decades" --out "$fig/visibility-c-error.png"
"$bin" compare "$data/visibility-c-$method-rays.csv" "$data/visibility-c-direct-rays.csv" \
  --json "$data/visibility-c-error.json" > /dev/null
# What occlusion changes: the direct result with rays against without
"$bin" compare "$data/visibility-c-direct-rays.csv" "$data/visibility-c-direct-none.csv" \
  --json "$data/visibility-c-shadows.json" > /dev/null

macro VisFigN "$(awk -F, 'NR > 1 { m++ } END { print m }' "$data/visibility-c-direct-rays.csv")"
macro VisFigIterations "$iterations"
macro VisFigMethod "$(awk -v m="$method" -f "$here/csv.awk" -f <(echo 'BEGIN { print label(m); exit }'))"
macro VisFigMaxErr "$(sci "$(jq -r .all.max_abs "$data/visibility-c-error.json")")"
macro VisFigMeanErr "$(sci "$(jq -r .all.mean_abs "$data/visibility-c-error.json")")"
macro VisFigShadowMax "$(sci "$(jq -r .all.max_abs "$data/visibility-c-shadows.json")")"
macro VisFigErrorDecades "$error_decades"
