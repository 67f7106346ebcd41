# Error of one solve against direct as the fits' singular-value cutoff moves
# (issue 7; experiments/stability.sh), per method, scene A: flat while the
# cutoff stays below 1 / (the fits' condition number), rising beyond. The
# dashed line is the default cutoff. Reads gen/data/cutoff-METHOD.dat
# (cutoff, max abs error).
load "experiments/plots/common.gp"
unset xtics
# Every fourth decade: at print size every decade would overlap
set xtics 1e4
set ytics 100
set format x "10^{%L}"
set xlabel "fit cutoff (relative singular value)"
set ylabel "max abs error"
set title "scene A: error against the fit cutoff" offset 0,-0.6
set arrow from default_cutoff, graph 0 to default_cutoff, graph 1 nohead lc rgb '#777777' dt 2
cmd = ""
do for [i = 2:4] {
  f = sprintf("%s/data/cutoff-%s.dat", gen, word(methods, i))
  if (nonempty(f)) { cmd = cmd . sprintf("'%s' using 1:2 with linespoints ls %d title '%s', ", f, i, mlabel[i]) }
}
eval "plot " . cmd[1:strlen(cmd) - 2]
