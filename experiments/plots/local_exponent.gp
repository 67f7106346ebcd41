# Local exponents log(t2/t1) / log(N2/N1) between successive sizes, against
# the geometric mean of the two N (log x axis, linear y): a regime change,
# such as the cost model moving K, shows as a jump. Solid, filled: the
# cost model's K, each point labelled "K1>K2" where K changed between the two
# sizes (box methods only: direct and mlfmm have no K); dashed, open: K = 7.
# Grey: the seed's exponents 2, 1.5 and 4/3, and 1 (linear: mlfmm's aim).
load "experiments/plots/common.gp"

set xlabel "N (patches, geometric mean of successive sizes)"
set ylabel "local exponent b"
set title sprintf("%s: local timing exponents", sceneName) offset 0,-0.6
unset logscale y
set format y "%.1f"
set mytics 2
set yrange [0:*]

cmd = "2 with lines lc rgb '#999999' dt 3 lw 0.8 notitle, 1.5 with lines lc rgb '#999999' dt 3 lw 0.8 notitle, 4.0/3 with lines lc rgb '#bbbbbb' dt 3 lw 0.8 notitle, 1 with lines lc rgb '#bbbbbb' dt 3 lw 0.8 notitle, "
do for [i = 1:nmethods] {
  f = data("local", i)
  if (nonempty(f)) {
    cmd = cmd . sprintf("'%s' using 1:2 with linespoints ls %d title '%s', ", f, i, mlabel[i])
    if (boxmethod(i)) {
      cmd = cmd . sprintf("'%s' using 1:2:(($3 == $4) ? '' : sprintf('%%d>%%d', $3, $4)) with labels offset 0,0.7 font ',6' tc rgb mcolor[%d] notitle, ", f, i)
    }
  }
  g = data("local7", i)
  if (boxmethod(i) && nonempty(g)) {
    cmd = cmd . sprintf("'%s' using 1:2 with linespoints ls %d title '%s, K = 7', ", g, 10 + i, mlabel[i])
  }
}
eval "plot " . cmd[1:strlen(cmd) - 2]
