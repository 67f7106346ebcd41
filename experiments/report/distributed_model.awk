# The cost model of the report's "Beyond one machine" (issue 13, part 7),
# from results/distributed/summary.csv (experiments/distributed.sh): at
# each scene's largest N, for P ranks, the slowest rank's compute time
# (measured stage times times its share of each stage's work), plus the
# time to receive its locally essential tree's remote part each apply:
#
#   T(P) = compute_max + peers * ALPHA + bytes / BETA,
#   bytes = multipoles * values_per_multipole * bytes_per_value
#         + patches * 3 * bytes_per_value      (3 channels of x per patch)
#
# with no overlap of communication and computation (a bound from above:
# PVFMM and exafmm overlap the exchange with the P2P pass). ALPHA and BETA
# are a cluster network's, not this machine's: assumed, not measured, and
# quoted in the text from here. Writes OUT_TABLE (the table's rows) and
# OUT_NUMBERS (macros).
#   awk -v OUT_TABLE=... -v OUT_NUMBERS=... -f csv.awk -f distributed_model.awk summary.csv

BEGIN {
  ALPHA = 2e-6    # seconds per message (MPI latency on InfiniBand, order of)
  BETA = 10e9     # bytes per second (a 100 Gb/s link, order of)
}

{
  s = v("scene"); n = v("n") + 0; p = v("ranks") + 0
  key = s SUBSEP n SUBSEP p
  seen[key] = 1
  if (n > nmax[s]) nmax[s] = n
  if (p > pmax) pmax = p
  if (p == 1) {
    apply[s, n] = v("apply_s"); setup[s, n] = v("setup_s")
    p2p[s, n] = v("p2p_s"); m2l[s, n] = v("m2l_s")
    stages[s, n] = v("compute_max_s")
    vpm = v("values_per_multipole"); bpv = v("bytes_per_value")
  }
  cmax[key] = v("compute_max_s"); cmean[key] = v("compute_mean_s")
  mult[key] = v("multipoles_max"); pat[key] = v("patches_max"); peers[key] = v("peers_max")
}

function bytes(key) { return mult[key] * vpm * bpv + pat[key] * 3 * bpv }
function model(key) { return cmax[key] + peers[key] * ALPHA + bytes(key) / BETA }
function pct(x) { return sprintf("%.0f", 100 * x) }
function secs(x) { return x >= 10 ? sprintf("%.0f", x) : sprintf("%.2g", x) }

END {
  print "\\begin{tabular}{lrrrrrrrrrr}\n\\toprule" > OUT_TABLE
  print "Scene & $N$ & $P$ & Compute & max/mean & Multipoles & Patches & Peers & kB & Modelled & Speedup \\\\" > OUT_TABLE
  print "\\midrule" > OUT_TABLE
  nscenes = split("a b", scenes, " ")
  for (k = 1; k <= nscenes; k++) {
    s = scenes[k]; n = nmax[s]
    if (n == "") continue
    t1 = model(s SUBSEP n SUBSEP 1)
    first = 1
    for (p = 1; p <= pmax; p *= 2) {
      key = s SUBSEP n SUBSEP p
      if (!(key in seen)) continue
      t = model(key)
      printf "%s & %s & %d & %s & %s & %d & %d & %d & %s & %s & %s \\\\\n",
        (first ? sname(s) : ""), (first ? n : ""), p, ms(cmax[key]),
        (cmean[key] > 0 ? sprintf("%.2f", cmax[key] / cmean[key]) : "--"),
        mult[key], pat[key], peers[key], sprintf("%.0f", bytes(key) / 1000), ms(t),
        sprintf("%.1f", t1 / t) > OUT_TABLE
      first = 0
      if (p == pmax) {
        big[s] = key
        speedup[s] = t1 / t
        comm[s] = (t - cmax[key]) / t
        imbalance[s] = (cmean[key] > 0 ? cmax[key] / cmean[key] : 1)
      }
      if (p == 8) speedup8[s] = t1 / t
    }
    if (k < nscenes) print "\\midrule" > OUT_TABLE
    S = sname(s)
    printf "\\newcommand{\\DistN%s}{%s}\n", S, n > OUT_NUMBERS
    printf "\\newcommand{\\DistApply%s}{%s}\n", S, ms(apply[s, n]) > OUT_NUMBERS
    printf "\\newcommand{\\DistSetup%s}{%s}\n", S, secs(setup[s, n]) > OUT_NUMBERS
    printf "\\newcommand{\\DistSetupApplies%s}{%.2g}\n", S, setup[s, n] / apply[s, n] > OUT_NUMBERS
    printf "\\newcommand{\\DistPtwoPShare%s}{%s}\n", S, (stages[s, n] > 0 ? pct(p2p[s, n] / stages[s, n]) : "0") > OUT_NUMBERS
    printf "\\newcommand{\\DistMtwoLShare%s}{%s}\n", S, (stages[s, n] > 0 ? pct(m2l[s, n] / stages[s, n]) : "0") > OUT_NUMBERS
    printf "\\newcommand{\\DistSpeedup%s}{%.1f}\n", S, speedup[s] > OUT_NUMBERS
    printf "\\newcommand{\\DistSpeedupEight%s}{%.1f}\n", S, speedup8[s] > OUT_NUMBERS
    printf "\\newcommand{\\DistEfficiency%s}{%s}\n", S, pct(speedup[s] / pmax) > OUT_NUMBERS
    printf "\\newcommand{\\DistComm%s}{%s}\n", S, pct(comm[s]) > OUT_NUMBERS
    printf "\\newcommand{\\DistImbalance%s}{%.2f}\n", S, imbalance[s] > OUT_NUMBERS
    printf "\\newcommand{\\DistPatches%s}{%d}\n", S, pat[big[s]] > OUT_NUMBERS
    printf "\\newcommand{\\DistMultipoles%s}{%d}\n", S, mult[big[s]] > OUT_NUMBERS
    printf "\\newcommand{\\DistPatchShare%s}{%s}\n", S, pct(pat[big[s]] / n) > OUT_NUMBERS
    printf "\\newcommand{\\DistPeers%s}{%d}\n", S, peers[big[s]] > OUT_NUMBERS
    printf "\\newcommand{\\DistKilobytes%s}{%.0f}\n", S, bytes(big[s]) / 1000 > OUT_NUMBERS
  }
  print "\\bottomrule\n\\end{tabular}" > OUT_TABLE
  printf "\\newcommand{\\DistMeasured}{1}\n" > OUT_NUMBERS
  printf "\\newcommand{\\DistRanks}{%d}\n", pmax > OUT_NUMBERS
  printf "\\newcommand{\\DistAlpha}{%g}\n", ALPHA * 1e6 > OUT_NUMBERS
  printf "\\newcommand{\\DistBeta}{%g}\n", BETA / 1e9 > OUT_NUMBERS
  printf "\\newcommand{\\DistMultipoleValues}{%d}\n", vpm > OUT_NUMBERS
  printf "\\newcommand{\\DistMultipoleBytes}{%s}\n", sprintf("%.1f", vpm * bpv / 1000) > OUT_NUMBERS
  printf "\\newcommand{\\DistValueBytes}{%d}\n", bpv > OUT_NUMBERS
}
