# Scaling summary -> the plots' point files (see data.sh); out = the folder.
{
  s = v("scene"); m = v("method"); n = v("n")
  if (v("status") == "extrapolated") {
    print n, v("apply_median_s") > (out "/extrap-" s "-" m ".dat")
    next
  }
  if (!ok()) next
  print n, v("apply_median_s"), v("setup_s") > (out "/time-" s "-" m ".dat")
  # Log axes: an error of exactly zero is no point
  f = v("error_reference") == "sampled-apply" ? "errs" : "err"
  mx = v("max_abs") + 0 > 0 ? v("max_abs") : "NaN"
  mn = v("mean_abs") + 0 > 0 ? v("mean_abs") : "NaN"
  print n, mx, mn > (out "/" f "-" s "-" m ".dat")
}
