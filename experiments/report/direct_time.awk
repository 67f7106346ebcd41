# The direct method's median time per iteration at the trade-off's N on
# scene S (awk -v S=a): read tradeoff/summary.csv, then scaling/summary.csv.
# Prints "seconds source N" (source: tradeoff or scaling), or nothing when
# neither has a measured direct run at that N. Used by the trade-off figure
# and table, so that both quote one direct time.
FILENAME ~ /tradeoff/ && v("scene") == S {
  n = v("n_requested")
  if (v("method") == "direct" && ok()) { own = v("apply_median_s"); ownN = v("n") }
  next
}
FILENAME ~ /scaling/ && v("scene") == S && v("n_requested") == n && v("method") == "direct" && ok() && v("extrapolated") == "0" {
  other = v("apply_median_s"); otherN = v("n")
}
END {
  if (own != "") print own, "tradeoff", ownN
  else if (other != "") print other, "scaling", otherN
}
