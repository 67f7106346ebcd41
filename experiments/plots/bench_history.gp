# Each benchmark of `make bench` across the runs in results/bench/history.csv
# (experiments/report/bench_history.awk): its median real time over its
# first recorded median, so that benchmarks of any size share one axis; a
# regression shows as a line going up. Tics: the commits (+: dirty tree).
load "experiments/plots/common.gp"
load sprintf("%s/data/bench-history.gp", gen)

set title "make bench: median time against the first run" offset 0,-0.6
set xlabel "run (commit)"
set ylabel "median time / first run's"
unset logscale x
set logscale y
set format y "%.2g"
set xrange [0.5:nruns + 0.5]
set mxtics 1
set key outside bottom center horizontal maxcols 2 Left reverse samplen 2.2 font ",6"
array bcolor[8] = ["#000000", "#0072B2", "#E69F00", "#D55E00", "#009E73", "#CC79A7", "#56B4E9", "#F0E442"]
plot for [k = 1:nbench] sprintf("%s/data/bench-history-%d.dat", gen, k) using 1:2 \
  with linespoints lc rgb bcolor[(k - 1) % 8 + 1] pt (k % 7 + 1) ps 0.5 lw 1 title bname[k], \
  1 with lines lc rgb "#999999" dt 3 notitle
