# The data side of numbers.sh: the five experiments' summary.csv files, then
# scaling/exponents.csv -> \newcommand lines. Every macro is defined whatever
# the data hold ("n/a" when a number cannot be computed), so the report
# always builds; the sentences say what the data show.

function mac(name, value) { printf "\\newcommand{\\%s}{%s}\n", name, value }
function geo(sum, cnt) { return cnt > 0 ? exp(sum / cnt) : "" }
function fmt2(x) { return x == "" ? "n/a" : sprintf("%.2f", x) }
function orna(x) { return x == "" ? "n/a" : x }
function join2(a, b) { return a == "" ? b : a " and " b }
# Distinct values of a parameter, in order of appearance.
function addList(name, value) {
  if ((name, value) in listed) return
  listed[name, value] = 1
  list[name] = list[name] (list[name] == "" ? "" : ", ") value
}

# Exponents (read last)
FILENAME ~ /exponents\.csv$/ {
  key = v("scene") SUBSEP v("method")
  eb[key] = v("exponent"); eci[key] = v("ci95"); eexp[key] = v("expected")
  elo[key] = v("n_min"); ehi[key] = v("n_max"); ept[key] = v("points")
  next
}

# Every summary row: its outcome
{
  x = v("experiment"); st = v("status")
  count[x]++
  if (st == "failed") failed[x]++
  if (st == "missing") missing[x]++
}

x == "scaling" {
  s = v("scene"); m = v("method"); q = v("n_requested")
  if (!(s in sseen)) { sseen[s] = 1; scenes[++ns] = s }
  key = s SUBSEP q SUBSEP m
  st_[key] = st; nn[s SUBSEP q] = v("n"); ap[key] = v("apply_median_s")
  mx[key] = v("max_abs"); mn[key] = v("mean_abs"); rf[key] = v("error_reference")
  if (!((s SUBSEP q) in qseen)) { qseen[s SUBSEP q] = 1; qs[s, ++nq[s]] = q }
  if (st == "ok" || st == "extrapolated") if (v("n") + 0 > nmax[s] + 0) { nmax[s] = v("n"); qmax[s] = q }
  if (m == "direct" && st == "ok" && v("extrapolated") == "0" && q + 0 > qdirect[s] + 0) qdirect[s] = q
}

# The parameters the runs used, for the text
x == "scaling" && v("method") != "direct" && defP == "" {
  defP = v("proxies"); defM = v("checks"); defRadius = v("radius"); defCutoff = v("fit_cutoff")
  defSProxy = v("s_proxy"); defSCheck = v("s_check")
}
x == "scaling" && v("method") == "pre-fmm-r" && defRProxy == "" { defRProxy = v("r_proxy"); defRCheck = v("r_check") }
x == "scaling" { scalingIts = v("iterations") }
x == "ablation" { ablK = v("k"); ablP = v("proxies"); ablM = v("checks") }
x == "tradeoff" {
  addList("P", v("proxies")); addList("K", v("boxes") == "0" ? "cost model" : v("boxes"))
  addList("Radius", sprintf("%.2f", v("radius"))); addList("Cutoff", pow10(v("fit_cutoff")))
  if (v("proxies") + 0 > 0) cpp = v("checks") / v("proxies")
}

x == "ablation" && st == "ok" {
  key = v("scene") SUBSEP v("method") SUBSEP v("s_proxy") SUBSEP v("s_check") SUBSEP v("r_check")
  abl[key] = v("max_abs"); ablN[v("scene")] = v("n")
}

x == "tradeoff" && st == "ok" {
  s = v("scene"); e = v("max_abs") + 0; t = v("apply_median_s") + 0
  if (e < VISIBLE && (!(s in tbt) || t < tbt[s])) {
    tbt[s] = t; tbe[s] = e
    tbd[s] = sprintf("%s with $P = %s$, $K = %s$, radius %.2f and cutoff %s", label(v("method")), v("proxies"), v("k"), v("radius"), pow10(v("fit_cutoff")))
  }
  tradeN[s] = v("n")
}

x == "threads" && st == "ok" {
  key = v("scene") SUBSEP v("method")
  th = v("threads")
  if (tlo == "" || th + 0 < tlo + 0) tlo = th
  if (th + 0 > thi + 0) thi = th
  tap[key SUBSEP th] = v("apply_median_s")
  if (!(key in tkseen)) { tkseen[key] = 1; tkeys[++ntk] = key }
  threadsN = v("n")
}

x == "converged" && st == "ok" {
  key = v("scene") SUBSEP v("n") SUBSEP v("method")
  it = v("iterations")
  if (clo == "" || it + 0 < clo + 0) clo = it
  if (it + 0 > chi + 0) chi = it
  cmx[key SUBSEP it] = v("max_abs")
  if (!(key in ckseen)) { ckseen[key] = 1; ckeys[++nck] = key }
}

END {
  split("direct pre-fmm-s pre-fmm-r slfmm", order, " ")

  # Outcomes (the provenance is provenance.awk's)
  runs = 0; bad = ""
  split("scaling ablation tradeoff threads converged", exps, " ")
  for (i = 1; i <= 5; i++) {
    runs += count[exps[i]]
    if (failed[exps[i]] + missing[exps[i]] > 0)
      bad = bad (bad == "" ? "" : "; ") exps[i] ": " failed[exps[i]] + 0 " failed, " missing[exps[i]] + 0 " missing"
  }
  mac("FailureSentence", bad == "" ? "Every configuration ran." : "Not every configuration ran (" bad "); they are marked in the tables and absent from the figures.")

  # Parameters
  mac("DefaultP", orna(defP)); mac("DefaultM", orna(defM))
  mac("DefaultRadius", defRadius == "" ? "n/a" : sprintf("%.3f", defRadius))
  mac("DefaultCutoff", pow10(defCutoff))
  mac("DefaultSProxy", orna(defSProxy)); mac("DefaultSCheck", orna(defSCheck))
  mac("DefaultRProxy", orna(defRProxy)); mac("DefaultRCheck", orna(defRCheck))
  mac("ScalingIterations", orna(scalingIts))
  mac("AblationK", orna(ablK)); mac("AblationP", orna(ablP)); mac("AblationM", orna(ablM))
  mac("TradePList", orna(list["P"])); mac("TradeKList", orna(list["K"]))
  mac("TradeRadiusList", orna(list["Radius"])); mac("TradeCutoffList", orna(list["Cutoff"]))
  mac("TradeChecksPerProxy", orna(cpp))

  # Scaling, per scene
  for (j = 1; j <= ns; j++) {
    s = scenes[j]; S = sname(s)
    qd = qdirect[s]
    mac("Nmax" S, orna(nmax[s]))
    mac("Ndirect" S, qd == "" ? "n/a" : nn[s SUBSEP qd])
    mac("HasExtrap" S, (qmax[s] + 0 > qd + 0) ? 1 : 0)
    for (i = 1; i <= 4; i++) {
      m = order[i]; M = mname(m)
      k = s SUBSEP qd SUBSEP m; d = s SUBSEP qd SUBSEP "direct"
      sp = (st_[k] == "ok" && st_[d] == "ok" && ap[k] + 0 > 0) ? ap[d] / ap[k] : ""
      mac("Speedup" M S, sp == "" ? "n/a" : ratio(sp))
      mac("MaxErr" M S, st_[k] == "ok" ? sci(mx[k]) : "n/a")
      k2 = s SUBSEP qmax[s] SUBSEP m; d2 = s SUBSEP qmax[s] SUBSEP "direct"
      sp2 = ((st_[k2] == "ok") && (st_[d2] == "extrapolated" || st_[d2] == "ok") && ap[k2] + 0 > 0) ? ap[d2] / ap[k2] : ""
      mac("SpeedupLargest" M S, sp2 == "" ? "n/a" : ratio(sp2))

      # Exponent, with what it says about the expected one
      ek = s SUBSEP m
      if (ek in eb) {
        b = eb[ek] + 0; ci = eci[ek] + 0; ex = eexp[ek] + 0
        verdict = (b - ci <= ex && ex <= b + ci) ? "consistent with" : (b > ex ? "steeper than" : "shallower than")
        text = sprintf("$%.2f \\pm %.2f$, %s the expected %.2f", b, ci, verdict, ex)
        if (ci > 0.25) text = text " (interval too wide to tell)"
        mac("Exp" M S, sprintf("%.2f", b))
        mac("ExpText" M S, text)
      } else {
        mac("Exp" M S, "n/a")
        mac("ExpText" M S, "not fitted (too few sizes)")
      }
    }

    # Accuracy of the fast methods at the sizes where all three were measured
    # end to end: geometric mean of the largest error, and visible errors
    sizes = 0
    for (i = 2; i <= 4; i++) { gs[i] = 0; gc[i] = 0; over[i] = 0; pts[i] = 0; rsum[i] = 0; rcnt[i] = 0 }
    for (t = 1; t <= nq[s]; t++) {
      q = qs[s, t]
      all = 1
      for (i = 2; i <= 4; i++) {
        k = s SUBSEP q SUBSEP order[i]
        if (st_[k] != "ok") { all = 0; continue }
        pts[i]++
        if (mx[k] + 0 > VISIBLE) over[i]++
        if (mn[k] + 0 > 0) { rsum[i] += log(mx[k] / mn[k]); rcnt[i]++ }
        if (rf[k] != "direct" || mx[k] + 0 <= 0) all = 0
      }
      if (!all || q + 0 < RANK_MIN_N) continue
      sizes++
      for (i = 2; i <= 4; i++) { gs[i] += log(mx[s SUBSEP q SUBSEP order[i]]); gc[i]++ }
      common[s SUBSEP q] = 1
    }
    most = ""; least = ""
    if (sizes > 0) {
      lo = ""; hi = ""
      for (i = 2; i <= 4; i++) { g[i] = gs[i] / gc[i]; if (lo == "" || g[i] < lo) lo = g[i]; if (hi == "" || g[i] > hi) hi = g[i] }
      # Within 1% counts as a tie
      for (i = 2; i <= 4; i++) {
        if (g[i] - lo <= log(1.01)) { most = join2(most, label(order[i])); mostSet[s, order[i]] = 1 }
        if (hi - g[i] <= log(1.01)) { least = join2(least, label(order[i])); leastSet[s, order[i]] = 1 }
      }
      agreeMost = (s, "pre-fmm-s") in mostSet
      agreeLeast = (s, "slfmm") in leastSet
      agree = agreeMost && agreeLeast ? "which agrees with the seed" : \
              agreeMost ? "which agrees with the seed on the most accurate method only" : \
              agreeLeast ? "which agrees with the seed on the least accurate method only" : \
              "which differs from the seed on both"
      if (hi - lo <= log(1.01)) agree = "so the data do not rank them"
      mac("AccuracySentence" S, sprintf("On scene %s, by the geometric mean of the largest error over the %d sizes from %d up measured end to end, the most accurate is %s and the least accurate %s, %s.", S, sizes, RANK_MIN_N, most, least, agree))
    } else {
      mac("AccuracySentence" S, sprintf("On scene %s no size has all three fast methods measured end to end, so they are not ranked.", S))
    }
    mac("MostAccurate" S, most == "" ? "n/a" : most)
    mac("LeastAccurate" S, least == "" ? "n/a" : least)

    vis = ""
    for (i = 2; i <= 4; i++) {
      M = mname(order[i])
      mac("OverCount" M S, over[i]); mac("ErrPoints" M S, pts[i])
      vis = vis (i == 2 ? "" : (i == 4 ? " and " : ", ")) sprintf("%s at %d of %d", label(order[i]), over[i], pts[i])
      mac("MaxMeanRatio" M S, rcnt[i] > 0 ? sprintf("%.0f", exp(rsum[i] / rcnt[i])) : "n/a")
    }
    mac("VisibleSentence" S, sprintf("On scene %s the largest error exceeds 1/255 for %s sizes.", S, vis))
    mac("PreSUnder" S, pts[2] == 0 ? "has no measurement" : (over[2] == 0 ? "stays below 1/255 at every size" : sprintf("exceeds 1/255 at %d of %d sizes", over[2], pts[2])))
  }

  # Is scene B harder than A? Per fast method, the geometric mean of the
  # largest error over the sizes both scenes have end to end.
  harder = 0; compared = 0; hlist = ""
  for (i = 2; i <= 4; i++) {
    sa = 0; sb = 0; c = 0
    for (t = 1; t <= nq["a"]; t++) {
      q = qs["a", t]
      if (!(("a" SUBSEP q) in common) || !(("b" SUBSEP q) in common)) continue
      sa += log(mx["a" SUBSEP q SUBSEP order[i]]); sb += log(mx["b" SUBSEP q SUBSEP order[i]]); c++
    }
    if (c == 0) continue
    compared++
    f = exp((sb - sa) / c)
    if (f > 1) harder++
    hlist = hlist (hlist == "" ? "" : ", ") sprintf("%s %s", label(order[i]), (f >= 1 ? factor(f) " times larger" : factor(1 / f) " times smaller"))
    mac("BOverA" mname(order[i]), factor(f))
  }
  if (compared == 0) hs = "The two scenes have no sizes in common to compare."
  else {
    who = harder == compared ? (compared == 3 ? "All three fast methods have" : "All the fast methods compared have") : \
          harder == 0 ? "None of the fast methods has" : sprintf("%d of the %d fast methods %s", harder, compared, harder == 1 ? "has" : "have")
    hs = sprintf("%s a larger error on scene B than on scene A at the same requested $N$ (geometric mean over those sizes: %s on B).", who, hlist)
  }
  mac("HarderSentence", hs)
  mac("HarderCount", harder)

  # Ablation: the seed's two artifacts, as factors on the largest error
  for (j = 1; j <= ns; j++) {
    s = scenes[j]; S = sname(s)
    a1 = abl[s SUBSEP "pre-fmm-r" SUBSEP "" SUBSEP "" SUBSEP "icosa"]
    a0 = abl[s SUBSEP "pre-fmm-r" SUBSEP "" SUBSEP "" SUBSEP "subset"]
    mac("RCheckFactor" S, (a1 != "" && a0 + 0 > 0) ? factor(a1 / a0) : "n/a")
    b1 = abl[s SUBSEP "pre-fmm-s" SUBSEP "icosa" SUBSEP "icosa-xyz" SUBSEP ""]
    b0 = abl[s SUBSEP "pre-fmm-s" SUBSEP "subset" SUBSEP "icosa-xyz" SUBSEP ""]
    mac("SProxyFactor" S, (b1 != "" && b0 + 0 > 0) ? factor(b1 / b0) : "n/a")
    mac("AblationN" S, orna(ablN[s]))
    mac("TradeN" S, orna(tradeN[s]))
    mac("TradeBest" S, (s in tbt) ? sprintf("%s: %s ms per iteration, largest error %s", tbd[s], ms(tbt[s]), sci(tbe[s])) : "no setting")
  }

  # Threads: the speed-up of the most threads over the fewest, per method
  smin = ""; smax = ""
  for (i = 1; i <= ntk; i++) {
    kl = tkeys[i] SUBSEP tlo; kh = tkeys[i] SUBSEP thi
    if (!(kl in tap) || !(kh in tap) || tap[kh] + 0 <= 0) continue
    r = tap[kl] / tap[kh]
    if (smin == "" || r < smin) smin = r
    if (smax == "" || r > smax) smax = r
  }
  mac("ThreadsLow", orna(tlo)); mac("ThreadsHigh", orna(thi)); mac("ThreadsN", orna(threadsN))
  mac("ThreadSpeedupMin", smin == "" ? "n/a" : sprintf("%.2f", smin))
  mac("ThreadSpeedupMax", smax == "" ? "n/a" : sprintf("%.2f", smax))

  # Converged against 3 iterations: the range of the ratio of largest errors
  rmin = ""; rmax = ""
  for (i = 1; i <= nck; i++) {
    kl = ckeys[i] SUBSEP clo; kh = ckeys[i] SUBSEP chi
    if (!(kl in cmx) || !(kh in cmx) || cmx[kl] + 0 <= 0) continue
    r = cmx[kh] / cmx[kl]
    if (rmin == "" || r < rmin) rmin = r
    if (rmax == "" || r > rmax) rmax = r
  }
  mac("ItersLow", orna(clo)); mac("ItersHigh", orna(chi))
  mac("ConvergedRatioMin", rmin == "" ? "n/a" : factor(rmin))
  mac("ConvergedRatioMax", rmax == "" ? "n/a" : factor(rmax))
}
