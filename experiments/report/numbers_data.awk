# The data side of numbers.sh: the five experiments' summary.csv files, then
# scaling/exponents.csv -> \newcommand lines. Every macro is defined whatever
# the data hold ("n/a" when a number cannot be computed), so the report
# always builds; the sentences say what the data show.

BEGIN {
  # An exponent's verdict counts as decided when its 95% interval is
  # narrower than this (issue 14's criterion).
  DECIDED_WIDTH = 0.2
}

function mac(name, value) { printf "\\newcommand{\\%s}{%s}\n", name, value }
function geo(sum, cnt) { return cnt > 0 ? exp(sum / cnt) : "" }
function fmt2(x) { return x == "" ? "n/a" : sprintf("%.2f", x) }
function orna(x) { return x == "" ? "n/a" : x }
function join2(a, b) { return a == "" ? b : a " and " b }
# A list joined with commas and a final "and".
function addItem(list, item, last) { return list == "" ? item : (last ? list " and " item : list ", " item) }
# A speed ratio as words: "4.1 times faster", "1.3 times slower", "as fast".
function faster(r) {
  if (r == "") return "n/a"
  if (r >= 1.05) return ratio(r) " times faster"
  if (r <= 1 / 1.05) return ratio(1 / r) " times slower"
  return "about as fast"
}
# Two speed ratios, scene A then B, as one phrase.
function pair(a, b,   wa, wb) {
  if (a == "" || b == "") return faster(a) " on A and " faster(b) " on B"
  wa = a >= 1.05 ? "f" : a <= 1 / 1.05 ? "s" : "e"
  wb = b >= 1.05 ? "f" : b <= 1 / 1.05 ? "s" : "e"
  if (wa == "f" && wb == "f") return ratio(a) " times faster on A and " ratio(b) " on B"
  if (wa == "s" && wb == "s") return ratio(1 / a) " times slower on A and " ratio(1 / b) " on B"
  return faster(a) " on A and " faster(b) " on B"
}
# N with a thousands separator, as the text writes it: 19962 -> 19{,}962.
function big(n,   s) {
  s = sprintf("%d", n)
  return length(s) > 4 ? substr(s, 1, length(s) - 3) "{,}" substr(s, length(s) - 2) : s
}
# Distinct values of a parameter, in order of appearance.
function addList(name, value) {
  if ((name, value) in listed) return
  listed[name, value] = 1
  list[name] = list[name] (list[name] == "" ? "" : ", ") value
}

# Exponents (read last)
FILENAME ~ /exponents\.csv$/ {
  # The text quotes the cost model's K (the K = 7 fits are in the table)
  if (v("boxes") != "" && v("boxes") != "auto") next
  key = v("scene") SUBSEP v("method")
  eb[key] = v("exponent"); eci[key] = v("ci95"); eexp[key] = v("expected")
  if (has("verdict")) everdict[key] = v("verdict")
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

# The text quotes the cost model's K (boxes 0); the K = 7 rows are in the tables
x == "scaling" && (v("boxes") == "" || v("boxes") == "0") {
  s = v("scene"); m = v("method"); q = v("n_requested")
  kk[s SUBSEP q SUBSEP m] = v("k")
  if (!(s in sseen)) { sseen[s] = 1; scenes[++ns] = s }
  key = s SUBSEP q SUBSEP m
  st_[key] = st; nn[s SUBSEP q] = v("n"); ap[key] = v("apply_median_s")
  su[key] = v("setup_s"); sbytes[key] = v("setup_bytes")
  mx[key] = v("max_abs"); mn[key] = v("mean_abs"); rf[key] = v("error_reference")
  if (!((s SUBSEP q) in qseen)) { qseen[s SUBSEP q] = 1; qs[s, ++nq[s]] = q }
  if (st == "ok" || st == "extrapolated") if (v("n") + 0 > nmax[s] + 0) { nmax[s] = v("n"); qmax[s] = q }
  if (m == "direct" && st == "ok" && v("extrapolated") == "0" && q + 0 > qdirect[s] + 0) qdirect[s] = q
}

# The parameters the runs used, for the text
x == "scaling" && v("method") != "direct" && v("method") != "mlfmm" && defP == "" {
  defP = v("proxies"); defM = v("checks"); defRadius = v("radius"); defCutoff = v("fit_cutoff")
  defSProxy = v("s_proxy"); defSCheck = v("s_check")
}
x == "scaling" && v("method") == "pre-fmm-r" && defRProxy == "" { defRProxy = v("r_proxy"); defRCheck = v("r_check") }
x == "scaling" { scalingIts = v("iterations") }
# Timing rounds (older summaries have none: one round)
x == "scaling" && ok() && v("extrapolated") == "0" && scalingRounds == "" {
  scalingRounds = has("timing_rounds") && v("timing_rounds") != "" ? v("timing_rounds") : 1
  scalingRoundApplies = v("timed_applies") != "" ? int(v("timed_applies") / scalingRounds + 0.5) : ""
}
# The drift between runs that floored the scaling intervals (run_drift.hpp; older summaries: none)
x == "scaling" && ok() && has("apply_drift_sd") && v("apply_drift_sd") != "" && scalingDrift == "" {
  scalingDrift = v("apply_drift_sd"); scalingDriftFrom = v("apply_drift_from")
}
x == "ablation" { ablK = v("k"); ablP = v("proxies"); ablM = v("checks") }
# (mlfmm has none of the box parameters, but its own)
x == "tradeoff" && v("method") == "mlfmm" {
  addList("Leaf", v("leaf_size")); addList("Order", v("order"))
  addList("MixedTol", v("mixed_tol") + 0 == 0 ? "0" : pow10(v("mixed_tol")))
}
x == "tradeoff" && v("method") != "mlfmm" {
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
    tbd[s] = v("method") == "mlfmm" ? sprintf("%s with leaf size %s, order %s and mixed-pair tolerance %s", label(v("method")), v("leaf_size"), v("order"), v("mixed_tol") + 0 == 0 ? "0" : pow10(v("mixed_tol"))) : \
      sprintf("%s with $P = %s$, $K = %s$, radius %.2f and cutoff %s", label(v("method")), v("proxies"), v("k"), v("radius"), pow10(v("fit_cutoff")))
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
  # Every method (csv.awk's METHOD); the seed's comparisons below use its
  # three box methods, order[2..4], and mlfmm has its own sentences
  for (i = 1; i <= NMETHODS; i++) order[i] = METHOD[i]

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
  mac("ScalingRounds", orna(scalingRounds))
  mac("ScalingRoundApplies", orna(scalingRoundApplies))
  mac("ScalingDriftSentence", scalingDrift == "" ? \
    "No comparison of two earlier runs was given (\\texttt{--drift}), so these intervals hold only the drift within this run." : \
    sprintf("A run's rounds see only the drift within that run, so every interval is at least $\\pm$%.0f\\%% wide: $e^{\\pm 1.96\\sqrt{2}\\,d}$ with $d = %.3f$, the drift per run that \\texttt{make reproducibility} measured between two earlier runs%s ($d^2$ is half the mean square log ratio of their medians: \\texttt{src/experiments/run\\_drift.hpp}); the fits leave it out, as a shift common to a run's sizes moves no exponent.", \
      100 * (exp(1.96 * sqrt(2) * scalingDrift) - 1), scalingDrift, scalingDriftFrom == "" ? "" : " at commit \\texttt{" substr(scalingDriftFrom, 1, 7) "}"))
  mac("AblationK", orna(ablK)); mac("AblationP", orna(ablP)); mac("AblationM", orna(ablM))
  mac("TradePList", orna(list["P"])); mac("TradeKList", orna(list["K"]))
  mac("TradeRadiusList", orna(list["Radius"])); mac("TradeCutoffList", orna(list["Cutoff"]))
  mac("TradeChecksPerProxy", orna(cpp))
  mac("TradeMlfmmSentence", list["Leaf"] == "" ? "MLFMM was not measured in these results." : \
    sprintf("MLFMM, which has none of these parameters, runs over its own: leaf size %s, Chebyshev order %s and mixed-pair tolerance %s (0: every mixed pair refined to direct pairs).", list["Leaf"], list["Order"], list["MixedTol"]))

  # Scaling, per scene
  for (j = 1; j <= ns; j++) {
    s = scenes[j]; S = sname(s)
    qd = qdirect[s]
    mac("Nmax" S, orna(nmax[s]))
    mac("Ndirect" S, qd == "" ? "n/a" : nn[s SUBSEP qd])
    mac("HasExtrap" S, (qmax[s] + 0 > qd + 0) ? 1 : 0)
    for (i = 1; i <= NMETHODS; i++) {
      m = order[i]; M = mname(m)
      k = s SUBSEP qd SUBSEP m; d = s SUBSEP qd SUBSEP "direct"
      sp = (st_[k] == "ok" && st_[d] == "ok" && ap[k] + 0 > 0) ? ap[d] / ap[k] : ""
      mac("Speedup" M S, sp == "" ? "n/a" : ratio(sp))
      mac("SpeedupText" M S, faster(sp)); spv[M, S] = sp
      mac("MaxErr" M S, st_[k] == "ok" ? sci(mx[k]) : "n/a")
      k2 = s SUBSEP qmax[s] SUBSEP m; d2 = s SUBSEP qmax[s] SUBSEP "direct"
      sp2 = ((st_[k2] == "ok") && (st_[d2] == "extrapolated" || st_[d2] == "ok") && ap[k2] + 0 > 0) ? ap[d2] / ap[k2] : ""
      mac("SpeedupLargest" M S, sp2 == "" ? "n/a" : ratio(sp2))
      mac("SpeedupLargestText" M S, faster(sp2)); spv2[M, S] = sp2

      # Exponent, with what it says about the expected one
      ek = s SUBSEP m
      if (ek in eb) {
        # The verdict decides only when the 95% interval does: it excludes
        # the expected exponent (steeper, shallower), or holds it and is
        # narrower than DECIDED_WIDTH (consistent); otherwise undecided.
        b = eb[ek] + 0; ci = eci[ek] + 0; ex = eexp[ek] + 0
        verdict = (ek in everdict && everdict[ek] != "") ? everdict[ek] : \
          (ept[ek] + 0 < 6 ? "undecided" : ex < b - ci ? "steeper" : ex > b + ci ? "shallower" : \
           2 * ci <= DECIDED_WIDTH ? "consistent" : "undecided")
        # A verdict column's own words, to the five used here
        verdict = verdict ~ /^steep/ ? "steeper" : verdict ~ /^shallow/ ? "shallower" : \
                  verdict ~ /^consist/ ? "consistent" : verdict ~ /^curved/ ? "curved" : "undecided"
        if (verdict == "steeper" || verdict == "shallower")
          text = sprintf("$%.2f \\pm %.2f$ (%s than %.2f", b, ci, verdict, ex)
        else if (verdict == "consistent")
          text = sprintf("$%.2f \\pm %.2f$ (consistent with %.2f", b, ci, ex)
        else if (verdict == "curved")
          text = sprintf("$%.2f \\pm %.2f$ (curved: no one exponent fits its sizes", b, ci)
        else
          text = sprintf("$%.2f \\pm %.2f$ (undecided", b, ci)
        # Steeper than direct only when the two intervals say so
        if (m != "direct" && ((s SUBSEP "direct") in eb) && \
            b - ci > eb[s SUBSEP "direct"] + eci[s SUBSEP "direct"])
          text = text sprintf(", and steeper than direct's %.2f", eb[s SUBSEP "direct"])
        text = text ")"
        verdicts[verdict]++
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
      if (j == 1)
        mac("AccuracySentence" S, sprintf("Ranked by the geometric mean of the largest error over the %d sizes from $N = %s$ up measured end to end, the most accurate on scene %s is %s and the least accurate %s, %s.", sizes, big(RANK_MIN_N), S, most, least, agree))
      else
        mac("AccuracySentence" S, sprintf("On scene %s (%d sizes) the same ranking puts %s first and %s last, %s.", S, sizes, most, least, agree))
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
    mac("VisibleSentence" S, over[2] + over[3] + over[4] == 0 ? \
      sprintf("On scene %s no fast method's largest error exceeds $1/255$ at any of its %d sizes.", S, pts[2]) : \
      sprintf("On scene %s the largest error exceeds $1/255$ for %s sizes.", S, vis))
    under[S] = pts[2] == 0 ? "has no measurement" : (over[2] == 0 ? "stays below $1/255$ at every size" : sprintf("exceeds $1/255$ at %d of %d sizes", over[2], pts[2]))
    mac("PreSUnder" S, under[S])
  }

  # The multi-level FMM (issue 11): measured or not, and per scene its
  # largest size with time, setup, memory, speed-ups and error there
  mlMeasured = 0
  for (j = 1; j <= ns; j++) {
    s = scenes[j]; S = sname(s); qml = ""
    for (t = 1; t <= nq[s]; t++) {
      q = qs[s, t]
      if (st_[s SUBSEP q SUBSEP "mlfmm"] == "ok" && (qml == "" || q + 0 > qml + 0)) qml = q
    }
    if (qml == "") {
      mac("MlfmmSentence" S, sprintf("Scene %s has no MLFMM row in these results: it was not measured.", S))
      continue
    }
    mlMeasured = 1
    k = s SUBSEP qml SUBSEP "mlfmm"; d = s SUBSEP qml SUBSEP "direct"; sl = s SUBSEP qml SUBSEP "slfmm"
    text = sprintf("On scene %s MLFMM runs up to $N = %s$, where one iteration takes %s ms after a setup of %.3g s", S, big(nn[s SUBSEP qml]), ms(ap[k]), su[k])
    if (sbytes[k] + 0 > 0) text = text sprintf(" (%s MB held)", sbytes[k] >= 1e7 ? sprintf("%.0f", sbytes[k] / 1e6) : sprintf("%.2g", sbytes[k] / 1e6))
    sp = ((st_[d] == "ok" || st_[d] == "extrapolated") && ap[k] + 0 > 0) ? ap[d] / ap[k] : ""
    ss = (st_[sl] == "ok" && ap[k] + 0 > 0) ? ap[sl] / ap[k] : ""
    if (sp != "") text = text sprintf(", %s per iteration than direct%s", faster(sp), st_[d] == "extrapolated" ? "'s extrapolated time" : "")
    if (ss != "") text = text sprintf(" and %s than SLFMM", faster(ss))
    text = text sprintf("; its largest error there is %s (mean %s, %s).", sci(mx[k]), sci(mn[k]), \
      rf[k] == "sampled-apply" ? "one apply on sampled receivers" : "end to end against direct")
    # The sizes where its largest error exceeds 1/255
    over_ = 0; pts_ = 0
    for (t = 1; t <= nq[s]; t++) {
      q = qs[s, t]; k = s SUBSEP q SUBSEP "mlfmm"
      if (st_[k] != "ok") continue
      pts_++; if (mx[k] + 0 > VISIBLE) over_++
    }
    text = text (over_ == 0 ? sprintf(" Its largest error stays below $1/255$ at all %d sizes.", pts_) : \
      sprintf(" Its largest error exceeds $1/255$ at %d of its %d sizes.", over_, pts_))
    mac("MlfmmSentence" S, text)
  }
  mac("MlfmmMeasured", mlMeasured)

  # What "undecided" means, said once
  nv = verdicts["consistent"] + verdicts["steeper"] + verdicts["shallower"] + verdicts["curved"] + verdicts["undecided"]
  curved = verdicts["curved"] + 0 == 0 ? "" : sprintf(" %d of them %s curved: the interval holds the expected exponent, but the residuals, against the repeat-calibrated errors of the points, reject a single power law ($\\chi^2$ at 5\\%%), so no one exponent describes those sizes.", verdicts["curved"], verdicts["curved"] == 1 ? "is" : "are")
  mac("VerdictNote", verdicts["undecided"] + 0 == 0 ? sprintf("Every one of the %d fits of the cost model's $K$ decides its verdict: its 95\\%% interval either excludes the expected exponent or holds it and is narrower than %.1f, or its residuals reject one power law.%s", nv, DECIDED_WIDTH, curved) : \
    sprintf("A verdict is decided when the 95\\%% interval excludes the expected exponent (steeper, shallower), holds it and is narrower than %.1f (consistent), or the residuals reject one power law (curved);%s %d of the %d fits of the cost model's $K$ %s undecided: %s interval holds the expected exponent but is wider than that, or %s on fewer than six sizes.", DECIDED_WIDTH, curved, verdicts["undecided"], nv, verdicts["undecided"] == 1 ? "is" : "are", verdicts["undecided"] == 1 ? "its" : "their", verdicts["undecided"] == 1 ? "rests" : "they rest"))

  # Pre-FMM S against 1/255 on both scenes, said once when it is the same
  mac("PreSUnderBoth", under["A"] == under["B"] ? under["A"] " on both scenes" : under["A"] " on scene A and " (under["B"] ~ /^stays/ ? "stays below it at every size" : under["B"]) " on scene B")

  # Speed-ups on both scenes in one phrase, without saying "faster" twice
  for (i = 2; i <= 4; i++) {
    M = mname(order[i])
    mac("SpeedupPair" M, pair(spv[M, "A"], spv[M, "B"]))
    mac("SpeedupLargestPair" M, pair(spv2[M, "A"], spv2[M, "B"]))
  }

  # Where the cost model picks K = 1 the box method is the direct sum in
  # another order; and where the fast methods lose to direct at all.
  k1 = ""; slow = ""; nslow = 0
  for (j = 1; j <= ns; j++) {
    s = scenes[j]
    for (t = 1; t <= nq[s]; t++) {
      q = qs[s, t]; d = s SUBSEP q SUBSEP "direct"
      for (i = 2; i <= 4; i++) {
        k = s SUBSEP q SUBSEP order[i]
        if (st_[k] != "ok" || st_[d] != "ok" || ap[k] + 0 <= 0) continue
        r = ap[d] / ap[k]
        if (kk[k] == "1") k1 = addItem(k1, sprintf("%s on %s at $N = %s$ (%s than direct)", label(order[i]), sname(s), big(nn[s SUBSEP q]), faster(r)), 0)
        if (r < 1 / 1.05) { nslow++; if (slowmax == "" || 1 / r > slowmax) { slowmax = 1 / r; slowat = sprintf("%s on %s at $N = %s$, $K = %s$", label(order[i]), sname(s), big(nn[s SUBSEP q]), kk[k]) } }
      }
    }
  }
  mac("KOneSentence", k1 == "" ? "The cost model never picks $K = 1$ here." : \
    "Where the cost model picks $K = 1$, one box holds every patch and the method is the direct sum in another order, exact up to rounding: " k1 ".")
  mac("SlowerSentence", nslow == 0 ? "Every fast run is faster than direct at the same $N$." : \
    sprintf("In %d of the fast runs the box method is slower than direct at the same $N$, at worst %s times (%s): the cost model counts kernel evaluations only, not the fits' products or the loops' overheads, so at small $N$ its choice can lose to the direct sum, which it does not fall back to.", nslow, ratio(slowmax), slowat))

  # The steepest step between successive measured sizes, per scene and fast
  # method, with the K on either side (a jump in K is a regime change)
  steep = ""
  for (j = 1; j <= ns; j++) {
    s = scenes[j]
    for (i = 2; i <= 4; i++) {
      best = ""; m = order[i]
      for (t = 2; t <= nq[s]; t++) {
        k0 = s SUBSEP qs[s, t - 1] SUBSEP m; k1_ = s SUBSEP qs[s, t] SUBSEP m
        if (st_[k0] != "ok" || st_[k1_] != "ok" || ap[k0] + 0 <= 0) continue
        n0 = nn[s SUBSEP qs[s, t - 1]]; n1 = nn[s SUBSEP qs[s, t]]
        if (n1 + 0 <= n0 + 0) continue
        lb = log(ap[k1_] / ap[k0]) / log(n1 / n0)
        if (best == "" || lb > best) { best = lb; bdesc = sprintf("%s on %s, $N = %s$ to $%s$: time $\\times %s$, local exponent %.1f, $K$ %s", label(m), sname(s), big(n0), big(n1), factor(ap[k1_] / ap[k0]), lb, (kk[k0] == kk[k1_] ? "stays " kk[k0] : kk[k0] " to " kk[k1_])) }
      }
      # Only steps clearly steeper than direct's N^2 are worth a remark
      if (best != "" && best > 2.2) steep = steep (steep == "" ? "" : "; ") bdesc
    }
  }
  mac("SteepSentence", steep == "" ? "No fast method's time grows faster than $N^{2.2}$ between two successive sizes." : \
    "Some steps between successive sizes are steeper than direct's $N^2$ (" steep "); at a fixed $K$ the near field grows as $N^2/K^3$, so where the cost model keeps $K$ while $N$ grows, a method's time follows that quadratic term until $K$ moves.")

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
    if (harder == 0)
      hs = hs " Here the seed's finding is reversed, and the likely reason is in the geometry: B's patches lie on five planes, so between two far boxes the cosines of (2) keep one sign and the kernel is smooth, which the fitted expansions reproduce, and pairs within one wall are exactly zero, as the subset proxies of a plane reproduce too; A's patches lie on spheres, whose surface turns away from the other spheres inside a box, where the clamps of (2) switch the kernel off along a curve that no smooth fit follows (\\texttt{docs/method.md}, section~5)."
  }
  mac("HarderSentence", hs)
  mac("HarderCount", harder)

  # The box census (numbers.sh, CENSUS: "scene boxes s_exact s_fitted
  # r_exact r_fitted" at the ablation's N and K)
  nc_ = split(ENVIRON["CENSUS"], cl, "\n")
  for (i = 1; i <= nc_; i++) {
    if (split(cl[i], cf, " ") < 6) continue
    cb[cf[1]] = cf[2]; cse[cf[1]] = cf[3]; cre[cf[1]] = cf[5]
  }

  # Ablation: the seed's two artifacts, as factors on the largest error
  for (j = 1; j <= ns; j++) {
    s = scenes[j]; S = sname(s)
    # Exact by construction: boxes with at most M patches are their own
    # subset R-check surface, so pre-FMM R is exact there and SLFMM's
    # R-side adds nothing to pre-FMM S's error
    es = ""
    if (s in cb) {
      sl = abl[s SUBSEP "slfmm" SUBSEP "subset" SUBSEP "icosa-xyz" SUBSEP "subset"]
      ps = abl[s SUBSEP "pre-fmm-s" SUBSEP "subset" SUBSEP "icosa-xyz" SUBSEP ""]
      pr = abl[s SUBSEP "pre-fmm-r" SUBSEP "" SUBSEP "" SUBSEP "subset"]
      if (cre[s] == cb[s]) {
        es = sprintf("On scene %s at $K = %s$ every one of the %d non-empty boxes holds at most $M = %s$ patches, so with the subset R-check each box is its own R-check surface and its R-expansion is exact: pre-FMM R is the direct sum up to rounding (largest error %s), and SLFMM reduces to pre-FMM S", S, ablK, cb[s], ablM, sci(pr))
        if (sl != "" && ps + 0 > 0 && abs(sl / ps - 1) < 1e-3) es = es sprintf(" (the same largest error, %s)", sci(sl))
        es = es sprintf("; %d of the boxes hold at most $P = %s$ and are their own S-expansion.", cse[s], ablP)
      } else
        es = sprintf("On scene %s at $K = %s$, %d of the %d non-empty boxes hold at most $M = %s$ patches (their subset R-check is exact) and %d at most $P = %s$ (their own S-expansion); the others are fitted.", S, ablK, cre[s], cb[s], ablM, cse[s], ablP)
    }
    mac("ExactSentence" S, es)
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
