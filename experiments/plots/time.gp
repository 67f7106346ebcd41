# Time against N on log-log axes, one line per method, measured points
# filled with error bars over the reported interval (the timing rounds'
# range widened to the applies' interquartile range: scaling_points.awk); direct's times extrapolated from its throughput (above the
# experiment's direct_max_n) open and dashed, never joined to measurements.
# col=2: time per iteration, with the fitted power lines of fit-exponents
# over their fit ranges (dashed, exponent in the key); col=3: setup time.
# series='' (default): the box methods with the cost model's K;
# series='7': with the seed's fixed K = 7 (direct and mlfmm, which have no K,
# are the same in both).
load "experiments/plots/common.gp"
if (!exists("col")) col = 2
if (!exists("series")) series = ""
load sprintf("%s/data/fits-%s.gp", gen, scene)

set xlabel "N (patches)"
set ylabel (col == 2 ? "time per iteration (s)" : "setup time (s)")
kname = (series eq "") ? "K from the cost model" : sprintf("K = %s", series)
set title sprintf("%s: %s, %s", sceneName, (col == 2 ? "time per iteration" : "setup"), kname) offset 0,-0.6

# The file of kind for method i in this series (direct and mlfmm have no K:
# the same series in both plots)
sdata(kind, i) = data(kind . (boxmethod(i) ? series : ""), i)
cmd = ""
do for [i = 1:nmethods] {
  f = sdata("time", i)
  if (nonempty(f)) {
    t = mlabel[i]
    b = (series eq "" || !boxmethod(i)) ? fitb[i] : fitb7[i]
    if (col == 2 && b == b) { t = sprintf("%s, fit N^{%.2f}", mlabel[i], b) }
    if (col == 2) {
      cmd = cmd . sprintf("'%s' using 1:2:4:5 with yerrorlines ls %d title '%s', ", f, i, t)
    } else {
      cmd = cmd . sprintf("'%s' using 1:3 with linespoints ls %d title '%s', ", f, i, t)
    }
    g = sdata("fit", i)
    if (col == 2 && nonempty(g)) { cmd = cmd . sprintf("'%s' using 1:2 with lines ls %d notitle, ", g, 20 + i) }
  }
  e = data("extrap", i)
  if (col == 2 && nonempty(e)) {
    cmd = cmd . sprintf("'%s' using 1:2 with linespoints ls %d title '%s (extrapolated)', ", e, 10 + i, mlabel[i])
  }
}
eval "plot " . cmd[1:strlen(cmd) - 2]
