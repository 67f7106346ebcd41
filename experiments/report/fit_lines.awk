# exponents.csv, then the scaling summary -> fit-S-M.dat: the fitted power line
# t = a N^b at both ends of its fit range, and fits-S.gp: gnuplot arrays
# fitb[i], fitci[i] of the methods in plot order (NaN where there is no fit).
#
# fit-exponents gives b but not a. Its fit is least squares in log-log, whose
# line passes through the centroid of the fitted points, so
# log a = mean(log t) - b mean(log N) over the same points (measured runs with
# N in [n_min, n_max]).
FILENAME ~ /exponents\.csv$/ {
  key = v("scene") SUBSEP v("method")
  b[key] = v("exponent"); ci[key] = v("ci95"); lo[key] = v("n_min"); hi[key] = v("n_max")
  next
}
ok() && v("extrapolated") == "0" {
  key = v("scene") SUBSEP v("method")
  scenes[v("scene")] = 1
  if (!(key in b) || v("n") + 0 < lo[key] + 0 || v("n") + 0 > hi[key] + 0) next
  sx[key] += log(v("n")); sy[key] += log(v("apply_median_s")); cnt[key]++
}
END {
  split("direct pre-fmm-s pre-fmm-r slfmm", order, " ")
  for (s in scenes) {
    gp = out "/fits-" s ".gp"
    print "array fitb[4]" > gp
    print "array fitci[4]" > gp
    for (i = 1; i <= 4; i++) {
      key = s SUBSEP order[i]
      if (!(key in cnt)) { print "fitb[" i "] = NaN; fitci[" i "] = NaN" > gp; continue }
      print "fitb[" i "] = " b[key] "; fitci[" i "] = " ci[key] > gp
      loga = sy[key] / cnt[key] - b[key] * sx[key] / cnt[key]
      f = out "/fit-" s "-" order[i] ".dat"
      print lo[key], exp(loga + b[key] * log(lo[key])) > f
      print hi[key], exp(loga + b[key] * log(hi[key])) > f
    }
  }
}
