#!/usr/bin/env bash
# The seed's Figures 1 to 8, rendered by `radfmm render` (Embree primary
# rays, PNG) from solves run here:
#   1-2  scenes A and B lit by the direct method's radiosity, flat and smooth;
#   3    the non-empty boxes of the K = 7 grid over each scene;
#   4-7  one box of scene B (K = 4, the corner of floor, back and red walls) with
#        its S-proxy, S-check, R-proxy and R-check surface, every strategy;
#   8    the two artifacts of the icosa strategies (R-check: pre-FMM R;
#        S-proxy: pre-FMM S) beside the subset strategies, rendered and as
#        error maps against direct on a shared scale.
# Also appends the numbers the captions quote to GENERATED/numbers.tex.
#
#   experiments/report/figures.sh MODE BUILD GENERATED FIGURES
#
# MODE quick uses N = 5,000 and 480-pixel images with one ray per pixel;
# full N = 20,000, 1024 pixels and 2 x 2 rays per pixel. Run from the
# repository root.
set -euo pipefail
here=$(dirname "$0")
# shellcheck source=experiments/report/figure_args.sh
. "$here/figure_args.sh" "$@"

if [ "$mode" = quick ]; then n=5000; else n=20000; fi
# Fixed Jacobi steps for every solve here: the update size is about 1e-5
# after 20 on both scenes, and the errors shown compare methods after the
# same steps, as the experiments do.
iterations=20
# The seed's K for the box structure and the artifacts; a coarser grid for
# one box's surfaces, so that its box holds more patches than P and M
# (about 700 at N = 20,000) and the subset strategies have a choice to make.
k=7
surface_k=4
# The box of Figures 4-7 (the patch nearest this point picks it) and the
# direction it is seen from: inside the room, in front, left and above.
box_at=540,20,540
view_dir=-1,0.7,-1.3

# The point rule, as the seed (its figures are what these reproduce)
solve() { "$bin" solve -q --n "$n" --form-factor point --iterations "$iterations" "$@"; }
render() { "$bin" render -q --n "$n" --width "$width" --samples "$samples" "$@"; }
# The same, printing what render reports on stderr (its box and timing lines).
render_report() {
  "$bin" render --n "$n" --width "$width" --samples "$samples" "$@" 2>&1 >/dev/null |
    grep -E '^(box |render:)'
}
# The largest absolute error of result $1 against $2 (radfmm compare's "all" row).
max_error() { "$bin" compare "$1" "$2" | awk '$1 == "all" {print $2}'; }

# Figures 1-2: the scenes, flat (each patch its radiosity) and smooth
for s in a b; do
  solve --scene "scenes/$s.json" --method direct --out "$data/scene-$s.csv"
  # Timed, for the text: the whole command's render and PNG, this mode's size
  seconds=$(render_report --scene "scenes/$s.json" --radiosity "$data/scene-$s.csv" \
    --out "$fig/scene-$s.png" | sed -n 's/^render: .* total \([0-9.]*\) s .*/\1/p')
  macro "RenderSeconds$(echo "$s" | tr a-z A-Z)" "${seconds:-?}"
  render --scene "scenes/$s.json" --radiosity "$data/scene-$s.csv" --smooth \
    --out "$fig/scene-$s-smooth.png"
done

# Figure 3: the box structure
for s in a b; do
  render --scene "scenes/$s.json" --radiosity "$data/scene-$s.csv" --boxes "$k" \
    --out "$fig/boxes-$s.png"
done

# Figures 4-7: one box's surfaces, every strategy
# Square images, lines thicker than the default: the report prints them small.
box_view=(--scene scenes/b.json --radiosity "$data/scene-b.csv" --boxes "$surface_k" --box-at "$box_at"
          --view-dir "$view_dir" --height "$width" --line-width "$((width / 350 + 1))" --surface)
surface() { render "${box_view[@]}" "$@"; }
surface_report() { render_report "${box_view[@]}" "$@"; }
box_patches=$(surface_report s-proxy --s-proxy subset --out "$fig/surface-s-proxy-subset.png" |
  sed -n 's/^box [0-9]* of K = [0-9]*: \([0-9]*\) patches.*/\1/p')
surface s-proxy --s-proxy icosa --out "$fig/surface-s-proxy-icosa.png"
surface s-check --s-check icosa --out "$fig/surface-s-check-icosa.png"
surface s-check --s-check icosa-xyz --out "$fig/surface-s-check-icosa-xyz.png"
surface r-proxy --r-proxy icosa --out "$fig/surface-r-proxy-icosa.png"
surface r-check --r-check subset --out "$fig/surface-r-check-subset.png"
surface r-check --r-check icosa --out "$fig/surface-r-check-icosa.png"

# Figure 8: the artifacts, each strategy pair on one error scale (the icosa one's)
artifact() {  # method surface-option name
  local method=$1 option=$2 name=$3 top=""
  for strategy in icosa subset; do
    local csv=$data/artifact-$option-$strategy.csv
    solve --scene scenes/b.json --method "$method" --boxes "$k" "--$option" "$strategy" \
      --out "$csv"
    render --scene scenes/b.json --radiosity "$csv" --out "$fig/artifact-$option-$strategy.png"
    local e
    e=$(max_error "$csv" "$data/scene-b.csv")
    top=${top:-$e}
    render --scene scenes/b.json --radiosity "$csv" --error-against "$data/scene-b.csv" \
      --error-max "$top" --out "$fig/artifact-$option-$strategy-error.png"
    macro "Artifact$name$([ "$strategy" = icosa ] && echo Icosa || echo Subset)" "$(sci "$e")"
  done
}
artifact pre-fmm-r r-check RCheck
artifact pre-fmm-s s-proxy SProxy

macro FigN "$n"
macro FigK "$k"
macro FigSurfaceK "$surface_k"
macro FigIterations "$iterations"
macro FigWidth "$width"
macro FigSamples "$((samples * samples))"
macro FigBoxPatches "${box_patches:-?}"
