# A scene as its camera sees it (the seed's Figures 1-2): every patch facing
# the camera as a disc at its centre, sized by its projected area, coloured
# by its radiosity (direct method, clamped to [0, 1]); far patches first.
# Data: gen/data/scene-S.dat from experiments/report/project.awk.
load "experiments/plots/common.gp"
set terminal pdfcairo enhanced color font "Latin Modern Sans,8" size 3.15in,2.4in
set output out
unset logscale
unset grid
unset key
unset border
unset tics
unset offsets
unset title
set size ratio -1
set xrange [-1.35:1.35]
set yrange [-1:1]
set object 1 rectangle from graph 0, graph 0 to graph 1, graph 1 behind fc rgb "#202020" fs solid noborder
# Point size: the disc's diameter in image units, in gnuplot's point-size
# units (pt 7 at ps 1 is about 1/14 of an image unit at this size), a
# little larger so that neighbours close the gaps between them.
plot sprintf("%s/data/scene-%s.dat", gen, scene) using 2:3:($4 * 14 * 1.4):5 with points pt 7 ps variable lc rgb variable
