# What the report's rendering scripts (figures.sh, visibility_figures.sh)
# share; sourced, not run, with `here` set to this folder and their
# arguments passed on:
#
#   . "$here/figure_args.sh" MODE BUILD GENERATED FIGURES
#
# sets mode, bin (BUILD/radfmm), gen, fig and data (GENERATED/data), makes
# the two folders, sets the images' width and rays per pixel by mode
# (quick: 480 pixels, one ray; full: 1024 pixels, 2 x 2), and defines sci
# and macro. Each script picks its own N.
# shellcheck shell=bash
# shellcheck disable=SC2034,SC2154  # its variables are the sourcing script's, which sets here
mode=$1
bin=$2/radfmm
gen=$3
fig=$4
data=$gen/data
mkdir -p "$data" "$fig"

if [ "$mode" = quick ]; then width=480; samples=1; else width=1024; samples=2; fi

# A number as the report prints it (csv.awk's sci).
sci() { awk -v x="$1" -f "$here/csv.awk" -f <(echo 'BEGIN { print sci(x); exit }'); }
# \newcommand{\NAME}{VALUE} appended to GENERATED/numbers.tex.
macro() { printf '\\newcommand{\\%s}{%s}\n' "$1" "$2" >> "$gen/numbers.tex"; }
