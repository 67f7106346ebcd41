# results/bench/history.csv -> bench-history-K.dat (K = 1, 2, ...: one per
# benchmark, in order of first appearance): the run's index (runs in file
# order, several per commit possible), its median time over the first
# run's median of the same benchmark, the median in ms; bench-history.gp:
# gnuplot variables nbench, the benchmark names bname[K] and the x tic
# labels (the commits, dirty ones with a +).
{
  run = v("commit") SUBSEP v("dirty") SUBSEP v("date")
  if (!(run in runIndex)) {
    runIndex[run] = ++nruns
    tic[nruns] = substr(v("commit"), 1, 7) (v("dirty") == "true" ? "+" : "")
  }
  b = v("benchmark")
  if (!(b in bIndex)) { bIndex[b] = ++nb; name[nb] = b; first[b] = v("median_ms") }
  print runIndex[run], v("median_ms") / first[b], v("median_ms") > (out "/bench-history-" bIndex[b] ".dat")
}
END {
  gp = out "/bench-history.gp"
  print "nbench = " nb > gp
  print "nruns = " nruns > gp
  print "array bname[" (nb > 0 ? nb : 1) "]" > gp
  for (k = 1; k <= nb; k++) print "bname[" k "] = \"" name[k] "\"" > gp
  printf "set xtics (" > gp
  for (r = 1; r <= nruns; r++) printf "%s\"%s\" %d", (r > 1 ? ", " : ""), tic[r], r > gp
  print ") rotate by 45 right font \",6\"" > gp
}
