# Error against N per method, log-log (the seed's Figures 9-11): col=2 the
# largest absolute radiosity error of any patch and channel, col=3 the mean.
# Three separate series, never joined: filled, solid: end to end after the
# run's fixed iterations, against the direct method in double after the
# same iterations; crosses, dotted: both solved to the converged tolerance
# (up to converged_max_n), against direct converged; open, dashed: one apply
# on sampled receivers (N above direct_max_n), a different quantity. Direct
# in float against the same double reference is the floor. Dashed grey: 1/255.
# The box methods with the cost model's K.
load "experiments/plots/common.gp"
if (!exists("col")) col = 2

set xlabel "N (patches)"
set ylabel (col == 2 ? "max abs error" : "mean abs error")
set title sprintf("%s: %s error against direct", sceneName, (col == 2 ? "largest" : "mean")) offset 0,-0.6

# The threshold as a function, so that the y range always includes it
cmd = "visible with lines lc rgb '#777777' dt 2 lw 1 title '1/255 (visible)', "
do for [i = 1:nmethods] {
  f = data("err", i)
  t = (i == 1) ? "direct (float vs double)" : mlabel[i]
  if (nonempty(f)) { cmd = cmd . sprintf("'%s' using 1:%d with linespoints ls %d title '%s', ", f, col, i, t) }
  c = data("conv", i)
  if (nonempty(c)) { cmd = cmd . sprintf("'%s' using 1:%d with linespoints ls %d title '%s (converged)', ", c, col, 30 + i, (i == 1) ? "direct" : mlabel[i]) }
  g = data("errs", i)
  if (nonempty(g)) { cmd = cmd . sprintf("'%s' using 1:%d with linespoints ls %d title '%s (sampled)', ", g, col, 10 + i, mlabel[i]) }
}
eval "plot " . cmd[1:strlen(cmd) - 2]
