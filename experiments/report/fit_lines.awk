# exponents.csv, then local-exponents.csv -> fit[K]-S-M.dat: the fitted power
# line t = c N^b at both ends of its fit range; fits-S.gp: gnuplot arrays
# fitb[i], fitci[i] (the cost model's K; direct) and fitb7[i], fitci7[i]
# (K = 7) of the methods in plot order (NaN where there is no fit);
# local[K]-S-M.dat: N (geometric mean of the two sizes), the local exponent,
# K at the smaller and the larger size.
function suffix(boxes) { return (boxes == "" || boxes == "auto" || boxes == "0") ? "" : boxes }
FILENAME ~ /local-exponents\.csv$/ {
  f = out "/local" suffix(v("boxes")) "-" v("scene") "-" v("method") ".dat"
  print v("n_mid"), v("local_exponent"), (v("k_lo") != "" ? v("k_lo") : "NaN"), (v("k_hi") != "" ? v("k_hi") : "NaN") > f
}
FILENAME ~ /(^|\/)exponents\.csv$/ {
  key = v("scene") SUBSEP v("method") SUBSEP suffix(v("boxes"))
  scenes[v("scene")] = 1
  b[key] = v("exponent"); ci[key] = v("ci95")
  f = out "/fit" suffix(v("boxes")) "-" v("scene") "-" v("method") ".dat"
  print v("n_min"), v("prefactor") * exp(v("exponent") * log(v("n_min"))) > f
  print v("n_max"), v("prefactor") * exp(v("exponent") * log(v("n_max"))) > f
  next
}
END {
  for (s in scenes) {
    gp = out "/fits-" s ".gp"
    printf "array fitb[%d]; array fitci[%d]; array fitb7[%d]; array fitci7[%d]\n", NMETHODS, NMETHODS, NMETHODS, NMETHODS > gp
    for (i = 1; i <= NMETHODS; i++) {
      for (j = 0; j <= 1; j++) {
        x = j ? "7" : ""
        key = s SUBSEP METHOD[i] SUBSEP x
        if (key in b) print "fitb" x "[" i "] = " b[key] "; fitci" x "[" i "] = " ci[key] > gp
        else print "fitb" x "[" i "] = NaN; fitci" x "[" i "] = NaN" > gp
      }
    }
  }
}
