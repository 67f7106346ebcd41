# Time against N on log-log axes, one line per method, measured points
# filled; direct's times extrapolated from its throughput (above the
# experiment's direct_max_n) open and dashed, never joined to measurements.
# col=2: time per iteration, with the fitted power lines of fit-exponents
# over their fit ranges (dashed, exponent in the key); col=3: setup time.
load "experiments/plots/common.gp"
if (!exists("col")) col = 2
load sprintf("%s/data/fits-%s.gp", gen, scene)

set xlabel "N (patches)"
set ylabel (col == 2 ? "time per iteration (s)" : "setup time (s)")
set title sprintf("%s: %s", sceneName, (col == 2 ? "time per Jacobi iteration" : "setup")) offset 0,-0.6

cmd = ""
do for [i = 1:4] {
  f = data("time", i)
  if (nonempty(f)) {
    t = mlabel[i]
    if (col == 2 && fitb[i] == fitb[i]) { t = sprintf("%s, fit N^{%.2f}", mlabel[i], fitb[i]) }
    cmd = cmd . sprintf("'%s' using 1:%d with linespoints ls %d title '%s', ", f, col, i, t)
    g = data("fit", i)
    if (col == 2 && nonempty(g)) { cmd = cmd . sprintf("'%s' using 1:2 with lines ls %d notitle, ", g, 20 + i) }
  }
  e = data("extrap", i)
  if (col == 2 && nonempty(e)) {
    cmd = cmd . sprintf("'%s' using 1:2 with linespoints ls %d title '%s (extrapolated)', ", e, 10 + i, mlabel[i])
  }
}
eval "plot " . cmd[1:strlen(cmd) - 2]
