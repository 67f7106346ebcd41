# Speed against accuracy (the tradeoff experiment): every setting of P, K,
# radius and fit cutoff as a point, time per iteration against the largest
# absolute error, per method; each method's Pareto front (the fastest
# setting at each error level, pareto.awk) as a step line; mlfmm, which has
# none of these parameters, over its own (leaf size, order, mixed-pair
# tolerance). Dashed: 1/255;
# solid black: the direct method's time at the same N.
load "experiments/plots/common.gp"

set xlabel "max abs error against direct"
set ylabel "time per iteration (s)"
set title sprintf("%s: speed against accuracy", sceneName) offset 0,-0.6
set format x "10^{%L}"
set xtics auto
set mxtics 10
set autoscale x
set offsets 0, 0, 0, 0
set key maxcols 2 width 1

# The x range: every point, and 1/255 inside it (stats cannot read log axes)
unset logscale
xmin = visible; xmax = visible
do for [i = 2:nmethods] {
  f = data("trade", i)
  if (nonempty(f)) {
    stats f using 1 nooutput
    xmin = (STATS_min < xmin) ? STATS_min : xmin
    xmax = (STATS_max > xmax) ? STATS_max : xmax
  }
}
# The direct method's time per iteration at the same N (build.sh writes it)
d = sprintf("%s/data/direct-trade-%s.dat", gen, scene)
hasdirect = nonempty(d)
if (hasdirect) { stats d using 1 nooutput; tdirect = STATS_min }
set logscale xy
set xrange [xmin / 2 : xmax * 2]
set arrow 1 from first visible, graph 0 to first visible, graph 1 nohead lc rgb "#777777" dt 2 lw 1 front
set label 1 "1/255" at first visible, graph 0.97 offset 0.4, 0 font ",7" tc rgb "#555555" front

cmd = ""
do for [i = 2:nmethods] {
  f = data("trade", i)
  g = data("front", i)
  if (nonempty(f)) {
    cmd = cmd . sprintf("'%s' using 1:2 with points lc rgb '%s' pt %d ps 0.45 title '%s', ", f, mcolor[i], mopen[i], mlabel[i])
    # The front in the same colour; the caption says what the steps are
  }
  if (nonempty(g)) {
    cmd = cmd . sprintf("'%s' using 1:2 with steps lc rgb '%s' lw 1.4 notitle, ", g, mcolor[i])
  }
}
if (hasdirect) { cmd = cmd . sprintf("%g with lines lc rgb '#000000' lw 1.2 title 'direct', ", tdirect) }
eval "plot " . cmd[1:strlen(cmd) - 2]
