# Trade-off summary -> trade-S-M.dat: max abs, time per iteration, P, K,
# radius, fit cutoff (ok runs only); out = the folder.
# Log axes: a setting with zero error cannot be drawn; said on stderr.
ok() && v("max_abs") + 0 <= 0 {
  printf "data.sh: tradeoff %s %s P=%s K=%s has zero error, not drawn\n", v("scene"), v("method"), v("proxies"), v("k") > "/dev/stderr"
  next
}
ok() {
  print v("max_abs"), v("apply_median_s"), v("proxies"), v("k"), v("radius"), v("fit_cutoff") \
    > (out "/trade-" v("scene") "-" v("method") ".dat")
}
